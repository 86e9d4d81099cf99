// `flotilla dds-config`: a Cyclone configuration for one host of a cluster.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "common/dds/cluster_config.h"
#include "common/log.h"
#include "tools/cli/commands.h"

namespace flotilla::tools {
namespace {

struct DdsConfigFlags {
  std::string interface;
  std::vector<std::string> peers;
  std::string template_path;
};

int RunDdsConfig(const DdsConfigFlags& f) {
  std::string tmpl = dds::ClusterTemplate();
  if (!f.template_path.empty()) {
    std::ifstream in(f.template_path);
    if (!in) return log::Fail(Status::Io("--template: cannot read " + f.template_path));
    std::stringstream s;
    s << in.rdbuf();
    tmpl = s.str();
  }
  Result<std::string> xml = dds::ClusterConfig(tmpl, f.interface, f.peers);
  if (!xml.ok()) return log::Fail(xml.status().Prefixed("--"));
  std::cout << xml.value();
  return kExitOk;
}

}  // namespace

void AddDdsConfigCommand(CLI::App& app, int* exit_code) {
  auto f = std::make_shared<DdsConfigFlags>();
  CLI::App* c = app.add_subcommand(
      "dds-config",
      "print a Cyclone DDS configuration for one host of a cluster: unicast discovery to the "
      "peers, no multicast (save it, then export CYCLONEDDS_URI=file://PATH)");
  c->add_option("--interface", f->interface, "the network interface that reaches the other hosts")
      ->required();
  c->add_option("--peer", f->peers,
                "a host to discover (address or DNS name; repeat; actors need only the "
                "learner's host)")
      ->required();
  c->add_option("--template", f->template_path,
                "template to fill (default: deploy/k8s/cluster.xml as built in)");
  c->callback([f, exit_code] { *exit_code = RunDdsConfig(*f); });
}

}  // namespace flotilla::tools
