#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/status.h"
#include "common/subprocess.h"

namespace flotilla::tools {

// Several hosts on this machine, for the multi-host tests and `flotilla bench scale`: one
// network namespace per host, each
// with a veth whose other end sits on a Linux bridge in a namespace of its own, addresses on
// a /24 that exists only inside these namespaces, and a Cyclone configuration per host made
// from the cluster template (deploy/k8s/cluster.xml) with that veth as the only interface
// and every host's address as a unicast peer: no multicast, nothing on the machine's own
// interfaces. Needs root and `ip`. The destructor deletes the namespaces (and with them the
// veths), so a failing test leaves nothing behind.
class NetnsHosts {
 public:
  // Empty when this process can make namespaces; otherwise why not (for GTEST_SKIP).
  static std::string Unavailable();
  // Hosts 1..hosts; `dir` (which must exist) holds the generated Cyclone configurations.
  static Result<std::unique_ptr<NetnsHosts>> Create(int hosts, const std::string& dir);
  ~NetnsHosts();
  NetnsHosts(const NetnsHosts&) = delete;
  NetnsHosts& operator=(const NetnsHosts&) = delete;

  std::string Address(int host) const;
  // Starts argv inside host's namespace with CYCLONEDDS_URI naming its configuration (or
  // `config_uri` when given).
  Result<Subprocess> Spawn(int host, const std::vector<std::string>& argv, bool capture_stdout,
                           const std::string& config_uri = "");
  // The command words that run a program inside host's namespace with its configuration,
  // for another launcher (`flotilla train --actor-wrap`).
  std::vector<std::string> Wrapper(int host) const;
  // Makes `name` resolve to host's address inside every host (ip netns exec mounts
  // /etc/netns/NS/hosts over /etc/hosts), as cluster DNS would.
  Status AddHostName(const std::string& name, int host);
  // Takes host's link down or up at the bridge: its traffic stops both ways, as when a
  // cable is pulled.
  Status SetLink(int host, bool up);
  // Deletes host's veth pair: the interface vanishes under the processes using it.
  Status DeleteLink(int host);

 private:
  NetnsHosts() = default;
  std::string HostNamespace(int host) const;
  std::string ConfigUri(int host) const;  // the host's generated Cyclone configuration

  std::string prefix_;  // unique to this cluster: names of its namespaces
  std::string dir_;
  std::vector<std::string> namespaces_;   // created so far, deleted in reverse order
  std::vector<std::string> hosts_lines_;  // AddHostName entries
  int hosts_ = 0;
};

}  // namespace flotilla::tools
