// flotilla-learner and flotilla-actor processes on the loopback DDS configuration.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <string>

#include "common/json_line.h"
#include "common/policy_file.h"
#include "common/subprocess.h"
#include "tests/support/dds_test_support.h"

namespace flotilla {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

std::string WriteLearnerExperiment(const testing::TempDir& dir) {
  const std::string path = dir.path() + "/experiment.textproto";
  std::ofstream(path) << "name: \"test\"\n"
                      << "scenario_file: \"" << FLOTILLA_SOURCE_DIR
                      << "/deploy/configs/paper_2usv.textproto\"\n"
                      << "actor { envs: 16 max_env_steps_per_s: 2000 "
                      << "exploration { warmup_steps: 1000 } }\n"
                      << "policy { hidden: 32 hidden: 32 }\n"
                      << "learner { min_size_to_sample: 1000 trainer { batch_size: 64 } "
                      << "eval_every: 100 eval_episodes: 10 publish_every: 10 }\n";
  return path;
}

TEST(LearnerProcessTest, TrainsOnTwoActorsWithEveryTransitionCountedOnBothSides) {
  testing::TempDir dir;
  const std::string exp = WriteLearnerExperiment(dir);
  const std::string run = testing::UniqueRun("learner");
  const std::string domain = std::to_string(testing::TestDomain());
  auto learner = Subprocess::Spawn(
      {std::string(FLOTILLA_BINARY_DIR) + "/bin/flotilla-learner", "--config", exp, "--run", run,
       "--run-dir", dir.path() + "/run", "--domain", domain, "--json"},
      true);
  ASSERT_TRUE(learner.ok()) << learner.status().message();
  std::vector<Subprocess> actors;
  for (int a = 1; a <= 2; ++a) {
    auto p =
        Subprocess::Spawn({testing::ActorBinary(), "--config", exp, "--run", run, "--actor-id",
                           std::to_string(a), "--domain", domain, "--max-steps", "8000", "--json"},
                          true);
    ASSERT_TRUE(p.ok()) << p.status().message();
    actors.push_back(std::move(p).value());
  }
  // The actors stop after 8000 env steps each (1000 warm-up, the rest on the learner's
  // policies), having had everything acknowledged.
  double sent = 0, newest_version = 0;
  for (Subprocess& a : actors) {
    const std::string out = a.ReadAll();
    EXPECT_EQ(a.Wait(), 0);
    const std::string last = out.substr(out.rfind('{'));
    sent += JsonNumber(last, "transitions_sent");
    newest_version = std::max(newest_version, JsonNumber(last, "policy_version"));
    EXPECT_EQ(JsonNumber(last, "transitions_dropped"), 0);
  }
  EXPECT_EQ(sent, 16000);
  EXPECT_GT(newest_version, 0) << "the actors never acted on a trained policy";
  // The learner has received every one of them and keeps training.
  std::string line;
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < deadline) {
    auto l = learner.value().ReadLine(milliseconds(500));
    if (l && JsonNumber(*l, "transitions") >= 16000 && JsonNumber(*l, "updates") >= 300) {
      line = *l;
      break;
    }
  }
  ASSERT_FALSE(line.empty()) << "the learner did not reach 16000 transitions and 300 updates";
  EXPECT_EQ(JsonNumber(line, "transitions"), 16000);
  EXPECT_EQ(JsonNumber(line, "gaps"), 0);
  EXPECT_EQ(JsonNumber(line, "rejected"), 0);
  learner.value().Signal(SIGTERM);
  const std::string rest = learner.value().ReadAll();
  EXPECT_EQ(learner.value().Wait(), 0);
  EXPECT_NE(rest.find("\"event\":\"final\""), std::string::npos);
  // What it leaves behind: a loadable policy and a metrics file with a header and rows.
  PolicyMeta meta;
  auto policy = LoadPolicy(dir.path() + "/run/policy.pb", &meta);
  ASSERT_TRUE(policy.ok()) << policy.status().message();
  EXPECT_EQ(policy.value().agents.size(), 2u);
  EXPECT_EQ(meta.scenario_name, "paper_2usv");
  std::ifstream metrics(dir.path() + "/run/metrics.csv");
  std::string header, row;
  std::getline(metrics, header);
  EXPECT_EQ(header.rfind("wall_s,env_transitions,updates", 0), 0u);
  EXPECT_TRUE(static_cast<bool>(std::getline(metrics, row)));
}

TEST(LearnerProcessTest, ABadExperimentIsRefusedWithTheField) {
  testing::TempDir dir;
  const std::string path = dir.path() + "/bad.textproto";
  std::ofstream(path) << "scenario_file: \"" << FLOTILLA_SOURCE_DIR
                      << "/deploy/configs/paper_2usv.textproto\"\n"
                      << "learner {\n  samples_per_insert: 64\n  error_buffer: 10\n}\n";
  auto p = Subprocess::Spawn({std::string(FLOTILLA_BINARY_DIR) + "/bin/flotilla-learner",
                              "--config", path, "--run", "x", "--run-dir", dir.path() + "/r"},
                             false);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p.value().Wait(), 2);
}

}  // namespace
}  // namespace flotilla
