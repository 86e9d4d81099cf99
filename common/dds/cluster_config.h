#pragma once

#include <string>
#include <vector>

#include "common/status.h"

namespace flotilla::dds {

// Fills the cluster template (deploy/k8s/cluster.xml) for one host: the network interface
// that reaches the other hosts and the unicast peer list (addresses or DNS names), so
// discovery needs no multicast. The rest of the template (participant indexes, lease,
// buffers) is kept as it is. Errors name the template element that is missing.
Result<std::string> ClusterConfig(const std::string& template_xml, const std::string& interface,
                                  const std::vector<std::string>& peers);

// deploy/k8s/cluster.xml as it was at build time.
const char* ClusterTemplate();

}  // namespace flotilla::dds
