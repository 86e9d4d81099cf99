// Sniffs every interface while a participant, reader and writer exchange data on the
// built-in configuration: DDS packets may appear on loopback only.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <linux/if_ether.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <netinet/ip.h>
#include <netinet/udp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>

#include "common/dds/domain.h"
#include "common/dds/topics.h"
#include "common/dds/weights_publisher.h"
#include "policy/random_policy.h"
#include "tests/support/dds_test_support.h"

namespace flotilla::dds {
namespace {

TEST(LoopbackOnlyTest, TheBuiltInConfigurationNamesLoopbackWithoutMulticast) {
  const std::string xml = dds::LoopbackConfig();
  EXPECT_NE(xml.find("<NetworkInterface name=\"lo\"/>"), std::string::npos);
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(xml.find("<Peer Address=\"127.0.0.1\"/>"), std::string::npos);
}

TEST(LoopbackOnlyTest, NoDdsPacketLeavesLoopback) {
  // Whatever CYCLONEDDS_URI says, Domain::Open without a configuration is loopback only.
  const int sock = socket(AF_PACKET, SOCK_DGRAM, htons(ETH_P_IP));
  if (sock < 0) GTEST_SKIP() << "needs CAP_NET_RAW (root) to open a packet socket";
  const unsigned lo = if_nametoindex("lo");
  const uint32_t domain_id = testing::TestDomain();
  const int first_port = 7400 + 250 * static_cast<int>(domain_id);

  auto domain = dds::Domain::Open(domain_id);
  ASSERT_TRUE(domain.ok()) << domain.status().message();
  EXPECT_NE(domain.value().configuration().find("loopback"), std::string::npos);
  auto weights = WeightsPublisher::Create(domain.value(), testing::UniqueRun("loopback"), 1);
  ASSERT_TRUE(weights.ok());
  const PolicyParams p = policy::RandomPolicy({{2, 4, 2}, {8}}, 1);

  int on_loopback = 0, elsewhere = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  uint64_t version = 1;
  while (std::chrono::steady_clock::now() < end) {
    weights.value()->Publish(p, version++);
    pollfd pfd{sock, POLLIN, 0};
    if (poll(&pfd, 1, 50) <= 0) continue;
    unsigned char buf[2048];
    sockaddr_ll from{};
    socklen_t len = sizeof(from);
    const ssize_t n = recvfrom(sock, buf, sizeof(buf), 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < static_cast<ssize_t>(sizeof(iphdr) + sizeof(udphdr))) continue;
    const auto* ip = reinterpret_cast<const iphdr*>(buf);
    if (ip->protocol != IPPROTO_UDP) continue;
    const auto* udp = reinterpret_cast<const udphdr*>(buf + ip->ihl * 4);
    const int port = ntohs(udp->dest);
    if (port < first_port || port >= first_port + 250) continue;
    if (from.sll_ifindex == static_cast<int>(lo)) {
      ++on_loopback;
    } else {
      ++elsewhere;
    }
  }
  close(sock);
  EXPECT_GT(on_loopback, 0) << "the sniffer saw no DDS traffic at all";
  EXPECT_EQ(elsewhere, 0);
}

}  // namespace
}  // namespace flotilla::dds
