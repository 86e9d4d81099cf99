// A learner and actors on three hosts: network namespaces made by the test (tools/NetnsHosts),
// real processes, Cyclone with unicast peers generated from deploy/k8s/cluster.xml.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tests/support/dds_test_support.h"
#include "tests/support/json_process.h"
#include "tests/support/small_experiment.h"
#include "tools/netns/netns_hosts.h"

namespace flotilla {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using std::chrono::seconds;

using testing::ActorIngest;
using testing::JsonProcess;
using testing::U;

class ClusterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = tools::NetnsHosts::Unavailable();
    if (!why.empty()) GTEST_SKIP() << why;
    auto c = tools::NetnsHosts::Create(3, dir_.path());
    ASSERT_TRUE(c.ok()) << c.status().message();
    cluster_ = std::move(c).value();
    run_ = testing::UniqueRun("cluster");
    experiment_ = testing::WriteSmallExperiment(dir_.path() + "/experiment.textproto", "cluster",
                                                "eval_every: 1000 checkpoint_every: 300");
  }

  std::unique_ptr<JsonProcess> StartLearner(bool resume = false) {
    std::vector<std::string> argv = {std::string(FLOTILLA_BINARY_DIR) + "/bin/flotilla-learner",
                                     "--config",
                                     experiment_,
                                     "--run",
                                     run_,
                                     "--run-dir",
                                     dir_.path() + "/run",
                                     "--json"};
    if (resume) argv.push_back("--resume");
    auto p = cluster_->Spawn(1, argv, true);
    EXPECT_TRUE(p.ok()) << p.status().message();
    return p.ok() ? std::make_unique<JsonProcess>(std::move(p).value()) : nullptr;
  }
  // Actor `host - 1` in host `host`, running until signalled.
  std::unique_ptr<JsonProcess> StartActor(int host) {
    auto p = cluster_->Spawn(host,
                             {testing::ActorBinary(), "--config", experiment_, "--run", run_,
                              "--actor-id", std::to_string(host - 1), "--json"},
                             true);
    EXPECT_TRUE(p.ok()) << p.status().message();
    return p.ok() ? std::make_unique<JsonProcess>(std::move(p).value()) : nullptr;
  }

  // Stops the actors (each drains its queue to the learner first) and checks that the
  // learner received exactly what each sent, in sequence, without rejects.
  void StopActorsAndCheckEveryTransitionArrived(std::vector<std::unique_ptr<JsonProcess>>& actors,
                                                JsonProcess& learner) {
    std::vector<uint64_t> sent;
    for (auto& a : actors) a->Signal(SIGTERM);
    for (auto& a : actors) {
      EXPECT_EQ(a->Finish(), 0);
      EXPECT_TRUE(a->last().value("stopping", false)) << a->last().dump();
      EXPECT_EQ(U(a->last(), "transitions_dropped"), 0u);
      EXPECT_EQ(U(a->last(), "transitions_queued"), 0u);
      sent.push_back(U(a->last(), "transitions_sent"));
    }
    const bool all = learner.WaitFor(
        [&](const json& l) {
          for (size_t i = 0; i < actors.size(); ++i) {
            if (U(ActorIngest(l, static_cast<uint32_t>(i + 1)), "transitions") != sent[i]) {
              return false;
            }
          }
          return true;
        },
        seconds(30));
    EXPECT_TRUE(all) << "sent " << sent[0] << " and " << sent[1]
                     << "; learner: " << learner.last().dump();
    EXPECT_EQ(U(learner.last(), "gaps"), 0u);
    EXPECT_EQ(U(learner.last(), "rejected"), 0u);
    learner.Signal(SIGTERM);
    EXPECT_EQ(learner.Finish(), 0);
  }

  testing::TempDir dir_;
  std::unique_ptr<tools::NetnsHosts> cluster_;
  std::string run_, experiment_;
};

TEST_F(ClusterTest, ALearnerTrainsOnActorsInTwoOtherHostsWithEveryTransitionDelivered) {
  auto learner = StartLearner();
  ASSERT_TRUE(learner);
  std::vector<std::unique_ptr<JsonProcess>> actors;
  for (int host : {2, 3}) actors.push_back(StartActor(host));
  ASSERT_TRUE(actors[0] && actors[1]);
  ASSERT_TRUE(learner->WaitFor([](const json& l) { return U(l, "updates") >= 2000; }, seconds(90)))
      << learner->last().dump();
  // Both actors act on the learner's current policies: each soon runs a version at least
  // as new as the one the learner had just published.
  const uint64_t version = U(learner->last(), "policy_version");
  for (auto& a : actors) {
    EXPECT_TRUE(
        a->WaitFor([&](const json& s) { return U(s, "policy_version") >= version; }, seconds(15)))
        << "learner at version " << version << ", actor: " << a->last().dump();
  }
  StopActorsAndCheckEveryTransitionArrived(actors, *learner);
}

TEST_F(ClusterTest, ACutLinkLosesNothingAndTheLearnerTrainsOnWithTheOtherHost) {
  auto learner = StartLearner();
  ASSERT_TRUE(learner);
  std::vector<std::unique_ptr<JsonProcess>> actors;
  for (int host : {2, 3}) actors.push_back(StartActor(host));
  ASSERT_TRUE(actors[0] && actors[1]);
  ASSERT_TRUE(learner->WaitFor(
      [](const json& l) {
        return U(l, "updates") >= 300 && U(ActorIngest(l, 2), "transitions") > 0 &&
               U(ActorIngest(l, 1), "transitions") > 0;
      },
      seconds(60)))
      << learner->last().dump();
  // Host 3's actor acts on the learner's weights, past its warm-up: one still waiting for
  // its first policy (slow delivery on a loaded box) would produce nothing to queue.
  ASSERT_TRUE(
      actors[1]->WaitFor([](const json& s) { return U(s, "policy_version") > 0; }, seconds(30)))
      << actors[1]->last().dump();

  actors[1]->ReadAvailable();  // what follows is from the cut on
  ASSERT_TRUE(cluster_->SetLink(3, false).ok());
  const auto cut_at = Clock::now();
  const uint64_t updates_at_cut = U(learner->last(), "updates");
  // Host 3's actor stops writing once the learner is silent for 3 s and keeps its batches
  // in its queue, within its cap. (Read first, as they come; the learner's lines wait in
  // their pipe and are read in order below.)
  EXPECT_TRUE(
      actors[1]->WaitFor([](const json& s) { return U(s, "transitions_queued") > 0; }, seconds(9)))
      << actors[1]->last().dump();
  // The learner noticed host 3's actor gone and went on training on host 2's data.
  EXPECT_TRUE(learner->WaitFor(
      [&](const json& l) {
        return !ActorIngest(l, 2).value("alive", true) && U(l, "updates") > updates_at_cut + 100;
      },
      seconds(7)))
      << learner->last().dump();
  // The cut lasts 8 s: a fault's length, not a wait for something to happen.
  while (Clock::now() < cut_at + seconds(8))
    actors[1]->WaitFor([](const json&) { return false; }, seconds(1));
  EXPECT_EQ(U(actors[1]->last(), "transitions_dropped"), 0u);
  ASSERT_TRUE(cluster_->SetLink(3, true).ok());
  // Back: the learner hears from the actor again and its queue empties.
  EXPECT_TRUE(learner->WaitFor(
      [](const json& l) { return ActorIngest(l, 2).value("alive", false); }, seconds(30)))
      << learner->last().dump();
  EXPECT_TRUE(actors[1]->WaitFor([](const json& s) { return U(s, "transitions_queued") < 16 * 64; },
                                 seconds(30)))
      << actors[1]->last().dump();
  StopActorsAndCheckEveryTransitionArrived(actors, *learner);
}

TEST_F(ClusterTest, AKilledLearnerResumesAndTheActorsReconnectByThemselves) {
  auto learner = StartLearner();
  ASSERT_TRUE(learner);
  std::vector<std::unique_ptr<JsonProcess>> actors;
  for (int host : {2, 3}) actors.push_back(StartActor(host));
  ASSERT_TRUE(actors[0] && actors[1]);
  ASSERT_TRUE(learner->WaitFor(
      [](const json& l) { return l.value("event", "") == "checkpoint" && U(l, "updates") >= 600; },
      seconds(90)))
      << learner->last().dump();
  const uint64_t checkpoint_updates = U(learner->last(), "updates");
  learner->Signal(SIGKILL);
  learner->Finish();
  // The actors notice that nothing drains their batches and keep them.
  for (auto& a : actors) {
    EXPECT_TRUE(
        a->WaitFor([](const json& s) { return U(s, "transitions_queued") > 0; }, seconds(15)))
        << a->last().dump();
  }

  auto resumed = StartLearner(/*resume=*/true);
  ASSERT_TRUE(resumed);
  ASSERT_TRUE(resumed->WaitFor([](const json& l) { return l.value("event", "") == "resumed"; },
                               seconds(60)))
      << resumed->last().dump();
  EXPECT_GE(U(resumed->last(), "updates"), checkpoint_updates);
  const uint64_t resumed_from = U(resumed->last(), "updates");
  // Training goes on from the checkpoint's count with both actors' data...
  ASSERT_TRUE(resumed->WaitFor(
      [&](const json& l) {
        return U(l, "updates") >= resumed_from + 200 && U(ActorIngest(l, 1), "transitions") > 0 &&
               U(ActorIngest(l, 2), "transitions") > 0;
      },
      seconds(60)))
      << resumed->last().dump();
  // ...and both actors run the resumed learner's weights: its incarnation's, although its
  // versions restarted below those the killed one had reached.
  const uint64_t incarnation = U(resumed->last(), "incarnation");
  ASSERT_NE(incarnation, 0u);
  for (auto& a : actors) {
    EXPECT_TRUE(a->WaitFor(
        [&](const json& s) {
          return U(s, "learner_incarnation") == incarnation &&
                 U(s, "policy_version") >= checkpoint_updates && U(s, "transitions_dropped") == 0;
        },
        seconds(20)))
        << "resumed learner " << incarnation << ", actor: " << a->last().dump();
  }
  for (auto& a : actors) a->Signal(SIGTERM);
  for (auto& a : actors) EXPECT_EQ(a->Finish(), 0);
  EXPECT_EQ(U(resumed->last(), "rejected"), 0u);
  resumed->Signal(SIGTERM);
  EXPECT_EQ(resumed->Finish(), 0);
}

TEST_F(ClusterTest, SigtermEndsAnActorWithinFiveSecondsAfterItsInterfaceVanished) {
  auto learner = StartLearner();
  ASSERT_TRUE(learner);
  auto actor = StartActor(3);
  ASSERT_TRUE(actor);
  ASSERT_TRUE(learner->WaitFor(
      [](const json& l) { return U(ActorIngest(l, 2), "transitions") > 0; }, seconds(60)))
      << learner->last().dump();
  ASSERT_TRUE(cluster_->DeleteLink(3).ok());
  actor->ReadAvailable();
  const auto t0 = Clock::now();
  actor->Signal(SIGTERM);
  // Its stdout closes when it exits: read until then, for 8 s at most.
  actor->WaitFor([](const json&) { return false; }, seconds(8));
  const double took = std::chrono::duration<double>(Clock::now() - t0).count();
  if (took >= 8) actor->Signal(SIGKILL);
  EXPECT_EQ(actor->Finish(), 0) << "after " << took << " s";
  EXPECT_LT(took, 5.0) << "last: " << actor->last().dump();
  EXPECT_TRUE(actor->last().value("stopping", false)) << actor->last().dump();
  learner->Signal(SIGTERM);
  EXPECT_EQ(learner->Finish(), 0);
}

}  // namespace
}  // namespace flotilla
