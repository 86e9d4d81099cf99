#include "tools/netns/netns_hosts.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "common/dds/cluster_config.h"

namespace flotilla::tools {
namespace {

// posix_spawn does not search PATH, and root's PATH has /usr/sbin anyway.
const char* kIp = "/usr/sbin/ip";

// Runs a command to completion; the error names the command.
Status Run(std::vector<std::string> argv) {
  if (argv[0] == "ip") argv[0] = kIp;
  auto p = Subprocess::Spawn(argv, /*capture_stdout=*/true);
  if (!p.ok()) return p.status();
  p.value().ReadAll();
  const int code = p.value().Wait();
  if (code == 0) return Status::Ok();
  std::string cmd;
  for (const std::string& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
  return Status::Error("'" + cmd + "' exited with " + std::to_string(code));
}

const char* kBridgeIf = "br0";
const char* kHostIf = "eth0";  // the host side of the veth in every host, named as in a pod

std::string BridgePort(int host) { return "h" + std::to_string(host); }

}  // namespace

std::string NetnsHosts::Unavailable() {
  if (geteuid() != 0) return "needs root to make network namespaces (CI runs as root)";
  if (!Run({"ip", "-V"}).ok()) return "needs the `ip` command (package iproute2)";
  return "";
}

Result<std::unique_ptr<NetnsHosts>> NetnsHosts::Create(int hosts, const std::string& dir) {
  static std::atomic<int> counter{0};
  std::unique_ptr<NetnsHosts> c(new NetnsHosts);
  c->prefix_ = "flotilla-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
  c->dir_ = dir;
  c->hosts_ = hosts;

  std::vector<std::string> peers;
  for (int h = 1; h <= hosts; ++h) peers.push_back(c->Address(h));

  const std::string bridge = c->prefix_ + "-bridge";
  auto in_ns = [](const std::string& ns, std::vector<std::string> cmd) {
    cmd.insert(cmd.begin(), {"ip", "-n", ns});
    return Run(cmd);
  };
  if (Status s = Run({"ip", "netns", "add", bridge}); !s.ok()) return s;
  c->namespaces_.push_back(bridge);
  for (const auto& cmd :
       std::vector<std::vector<std::string>>{{"link", "add", kBridgeIf, "type", "bridge"},
                                             {"link", "set", kBridgeIf, "up"},
                                             {"link", "set", "lo", "up"}}) {
    if (Status s = in_ns(bridge, cmd); !s.ok()) return s;
  }
  for (int h = 1; h <= hosts; ++h) {
    const std::string ns = c->HostNamespace(h);
    if (Status s = Run({"ip", "netns", "add", ns}); !s.ok()) return s;
    c->namespaces_.push_back(ns);
    // The pair is made in the bridge namespace with its other end put straight into the
    // host's, so no interface ever appears in the machine's own namespace.
    for (const auto& cmd : std::vector<std::vector<std::string>>{
             {"link", "add", BridgePort(h), "type", "veth", "peer", "name", kHostIf, "netns", ns},
             {"link", "set", BridgePort(h), "master", kBridgeIf},
             {"link", "set", BridgePort(h), "up"}}) {
      if (Status s = in_ns(bridge, cmd); !s.ok()) return s;
    }
    for (const auto& cmd : std::vector<std::vector<std::string>>{
             {"addr", "add", c->Address(h) + "/24", "dev", kHostIf},
             {"link", "set", kHostIf, "multicast", "off"},
             {"link", "set", kHostIf, "up"},
             {"link", "set", "lo", "up"}}) {
      if (Status s = in_ns(ns, cmd); !s.ok()) return s;
    }
    auto xml = dds::ClusterConfig(dds::ClusterTemplate(), kHostIf, peers);
    if (!xml.ok()) return xml.status();
    std::ofstream(dir + "/host" + std::to_string(h) + ".xml") << xml.value();
  }
  return c;
}

NetnsHosts::~NetnsHosts() {
  std::error_code ignored;
  for (int h = 1; h <= hosts_; ++h) {
    std::filesystem::remove_all("/etc/netns/" + HostNamespace(h), ignored);
  }
  for (auto it = namespaces_.rbegin(); it != namespaces_.rend(); ++it) {
    (void)Run({"ip", "netns", "delete", *it});
  }
}

std::string NetnsHosts::HostNamespace(int host) const {
  return prefix_ + "-h" + std::to_string(host);
}

std::string NetnsHosts::Address(int host) const { return "10.213.0." + std::to_string(host); }

Result<Subprocess> NetnsHosts::Spawn(int host, const std::vector<std::string>& argv,
                                     bool capture_stdout, const std::string& config_uri) {
  std::vector<std::string> cmd = {kIp, "netns", "exec", HostNamespace(host)};
  cmd.insert(cmd.end(), argv.begin(), argv.end());
  const std::string uri = config_uri.empty() ? ConfigUri(host) : config_uri;
  return Subprocess::Spawn(cmd, capture_stdout, {"CYCLONEDDS_URI=" + uri});
}

std::vector<std::string> NetnsHosts::Wrapper(int host) const {
  return {kIp,
          "netns",
          "exec",
          HostNamespace(host),
          "/usr/bin/env",
          "CYCLONEDDS_URI=" + ConfigUri(host)};
}

std::string NetnsHosts::ConfigUri(int host) const {
  return "file://" + dir_ + "/host" + std::to_string(host) + ".xml";
}

Status NetnsHosts::AddHostName(const std::string& name, int host) {
  hosts_lines_.push_back(Address(host) + " " + name);
  for (int h = 1; h <= hosts_; ++h) {
    const std::string dir = "/etc/netns/" + HostNamespace(h);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    std::ofstream out(dir + "/hosts");
    out << "127.0.0.1 localhost\n";
    for (const std::string& line : hosts_lines_) out << line << "\n";
    if (!out) return Status::Io(dir + "/hosts: cannot write");
  }
  return Status::Ok();
}

Status NetnsHosts::SetLink(int host, bool up) {
  return Run(
      {"ip", "-n", prefix_ + "-bridge", "link", "set", BridgePort(host), up ? "up" : "down"});
}

Status NetnsHosts::DeleteLink(int host) {
  return Run({"ip", "-n", prefix_ + "-bridge", "link", "del", BridgePort(host)});
}

}  // namespace flotilla::tools
