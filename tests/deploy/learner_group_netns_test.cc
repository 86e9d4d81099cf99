// Two learners on two hosts as one data-parallel group and two actors on a third: network
// namespaces made by the test (tools/NetnsHosts), real processes, Cyclone with unicast peers
// from deploy/k8s/cluster.xml, and the Gloo group over the namespaces' addresses.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/support/dds_test_support.h"
#include "tests/support/json_process.h"
#include "tests/support/small_experiment.h"
#include "tools/netns/netns_hosts.h"

namespace flotilla {
namespace {

using json = nlohmann::json;
using std::chrono::seconds;
using testing::JsonProcess;
using testing::U;

using testing::ReadFileBytes;

TEST(LearnerGroupNetnsTest, TwoLearnerHostsKeepBitIdenticalNetworksOnActorsOfAThird) {
  const std::string why = tools::NetnsHosts::Unavailable();
  if (!why.empty()) GTEST_SKIP() << why;
  testing::TempDir dir;
  auto cluster = tools::NetnsHosts::Create(3, dir.path());
  ASSERT_TRUE(cluster.ok()) << cluster.status().message();
  tools::NetnsHosts& hosts = *cluster.value();
  const std::string run = testing::UniqueRun("group_netns");
  const std::string exp =
      testing::WriteSmallExperiment(dir.path() + "/experiment.textproto", "group_netns",
                                    "replicas: 2 eval_every: 1000 checkpoint_every: 100");
  // Rank r on host r + 1, each with its own run folder as on separate machines.
  auto start_rank = [&](int rank, const std::string& store) {
    const int host = rank + 1;
    auto p =
        hosts.Spawn(host,
                    {std::string(FLOTILLA_BINARY_DIR) + "/bin/flotilla-learner", "--config", exp,
                     "--run", run, "--run-dir", dir.path() + "/host" + std::to_string(host),
                     "--json", "--rank", std::to_string(rank), "--group-store", store,
                     "--group-bind", hosts.Address(host), "--group-timeout", "30"},
                    true);
    EXPECT_TRUE(p.ok()) << p.status().message();
    return p.ok() ? std::make_unique<JsonProcess>(std::move(p).value()) : nullptr;
  };
  auto rank0 = start_rank(0, hosts.Address(1) + ":0");
  ASSERT_TRUE(rank0);
  ASSERT_TRUE(
      rank0->WaitFor([](const json& l) { return l.value("event", "") == "group"; }, seconds(30)));
  const int port = rank0->last().value("store_port", 0);
  ASSERT_GT(port, 0);
  auto rank1 = start_rank(1, hosts.Address(1) + ":" + std::to_string(port));
  ASSERT_TRUE(rank1);
  std::vector<std::unique_ptr<JsonProcess>> actors;
  for (int id : {1, 2}) {
    auto p = hosts.Spawn(3,
                         {testing::ActorBinary(), "--config", exp, "--run", run, "--actor-id",
                          std::to_string(id), "--json"},
                         true);
    ASSERT_TRUE(p.ok()) << p.status().message();
    actors.push_back(std::make_unique<JsonProcess>(std::move(p).value()));
  }
  // Both ranks train on their own actor's transitions, across the namespaces.
  for (JsonProcess* r : {rank0.get(), rank1.get()}) {
    ASSERT_TRUE(r->WaitFor([](const json& l) { return U(l, "updates") >= 500; }, seconds(120)))
        << r->last().dump();
  }
  EXPECT_GT(U(testing::ActorIngest(rank0->last(), 2), "transitions"), 0u) << rank0->last().dump();
  EXPECT_GT(U(testing::ActorIngest(rank1->last(), 1), "transitions"), 0u) << rank1->last().dump();
  rank0->Signal(SIGTERM);
  auto is_final = [](const json& l) { return l.value("event", "") == "final"; };
  ASSERT_TRUE(rank0->WaitFor(is_final, seconds(60)));
  ASSERT_TRUE(rank1->WaitFor(is_final, seconds(60)));
  const uint64_t updates = U(rank0->last(), "updates");
  EXPECT_EQ(U(rank1->last(), "updates"), updates);
  EXPECT_EQ(rank0->Finish(), 0);
  EXPECT_EQ(rank1->Finish(), 0);
  for (auto& a : actors) a->Signal(SIGTERM);
  for (auto& a : actors) EXPECT_EQ(a->Finish(), 0);
  // After the same updates on the two hosts the networks are the same, bit for bit.
  const std::string p0 = ReadFileBytes(dir.path() + "/host1/policy.pb");
  ASSERT_FALSE(p0.empty());
  EXPECT_TRUE(p0 == ReadFileBytes(dir.path() + "/host2/rank-1/policy.pb"))
      << "the ranks' policies differ after " << updates << " updates";
}

}  // namespace
}  // namespace flotilla
