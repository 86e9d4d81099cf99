#include "common/dds/cluster_config.h"

#include "common/dds/cluster_xml.h"

namespace flotilla::dds {
namespace {

// Replaces what lies between <tag> and </tag> (the first pair) with `body`.
Status ReplaceElementBody(std::string* xml, const std::string& tag, const std::string& body) {
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  const size_t begin = xml->find(open);
  const size_t end = begin == std::string::npos ? begin : xml->find(close, begin);
  if (end == std::string::npos) {
    return Status::BadInput("cluster template: no <" + tag + "> element");
  }
  xml->replace(begin + open.size(), end - begin - open.size(), body);
  return Status::Ok();
}

bool IsPlainName(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c == '<' || c == '>' || c == '"' || c == '&' || c == '\'' || c == ' ') return false;
  }
  return true;
}

}  // namespace

const char* ClusterTemplate() { return kClusterXml; }

Result<std::string> ClusterConfig(const std::string& template_xml, const std::string& interface,
                                  const std::vector<std::string>& peers) {
  if (!IsPlainName(interface)) {
    return Status::BadInput("interface: '" + interface + "' is not an interface name");
  }
  if (peers.empty()) return Status::BadInput("peer: at least one peer address is needed");
  std::string peer_list = "\n";
  for (const std::string& p : peers) {
    if (!IsPlainName(p)) return Status::BadInput("peer: '" + p + "' is not an address");
    peer_list += "        <Peer Address=\"" + p + "\"/>\n";
  }
  std::string xml = template_xml;
  Status s = ReplaceElementBody(&xml, "Interfaces",
                                "\n        <NetworkInterface name=\"" + interface + "\"/>\n      ");
  if (!s.ok()) return s;
  s = ReplaceElementBody(&xml, "Peers", peer_list + "      ");
  if (!s.ok()) return s;
  return xml;
}

}  // namespace flotilla::dds
