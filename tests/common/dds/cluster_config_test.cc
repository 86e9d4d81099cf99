#include "common/dds/cluster_config.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace flotilla::dds {
namespace {

std::string Template() {
  std::ifstream in(std::string(FLOTILLA_SOURCE_DIR) + "/deploy/k8s/cluster.xml");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ClusterConfigTest, FillsTheTemplatesInterfaceAndPeersAndKeepsTheRest) {
  const std::string tmpl = Template();
  ASSERT_NE(tmpl.find("<Peers>"), std::string::npos);
  auto xml = ClusterConfig(tmpl, "veth7", {"10.0.0.1", "learner.svc"});
  ASSERT_TRUE(xml.ok()) << xml.status().message();
  const std::string& x = xml.value();
  EXPECT_NE(x.find("<NetworkInterface name=\"veth7\"/>"), std::string::npos) << x;
  EXPECT_NE(x.find("<Peer Address=\"10.0.0.1\"/>"), std::string::npos);
  EXPECT_NE(x.find("<Peer Address=\"learner.svc\"/>"), std::string::npos);
  EXPECT_EQ(x.find("learner.example.internal"), std::string::npos) << "the template's peer stays";
  EXPECT_EQ(x.find("eth0\""), std::string::npos);
  EXPECT_NE(x.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(x.find("<LeaseDuration>"), std::string::npos);
}

TEST(ClusterConfigTest, BadInputIsNamed) {
  const std::string tmpl = Template();
  EXPECT_NE(ClusterConfig(tmpl, "eth0", {}).status().message().find("peer"), std::string::npos);
  EXPECT_NE(ClusterConfig(tmpl, "e<th", {"a"}).status().message().find("interface"),
            std::string::npos);
  EXPECT_NE(ClusterConfig(tmpl, "eth0", {"a\"b"}).status().message().find("peer"),
            std::string::npos);
  EXPECT_NE(ClusterConfig("<CycloneDDS/>", "eth0", {"a"}).status().message().find("<Interfaces>"),
            std::string::npos);
}

}  // namespace
}  // namespace flotilla::dds
