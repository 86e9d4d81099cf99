// Two flotilla-learner processes as one data-parallel group (learner.replicas: 2) with two
// actors, on the loopback DDS configuration and a Gloo group over loopback TCP.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "common/subprocess.h"
#include "tests/support/dds_test_support.h"
#include "tests/support/json_process.h"
#include "tests/support/json_support.h"
#include "tests/support/small_experiment.h"

namespace flotilla {
namespace {

using testing::ReadFileBytes;

// One run of a group: its experiment, names and the processes' common flags.
class LearnerGroupRun {
 public:
  LearnerGroupRun()
      : run_(testing::UniqueRun("group")),
        exp_(testing::WriteSmallExperiment(dir_.path() + "/experiment.textproto", "group",
                                           "replicas: 2 eval_every: 100 checkpoint_every: 100")) {}

  std::string run_dir() const { return dir_.path() + "/run"; }

  // Rank `rank` of the group, its stderr in `err_log`, joining the store at `store`.
  std::unique_ptr<testing::JsonProcess> StartRank(int rank, const std::string& store,
                                                  const std::string& err_log) {
    std::string cmd = "exec " + std::string(FLOTILLA_BINARY_DIR) + "/bin/flotilla-learner";
    for (const std::string& a :
         {std::string("--config"), exp_, std::string("--run"), run_, std::string("--run-dir"),
          run_dir(), std::string("--domain"), domain_, std::string("--json"), std::string("--rank"),
          std::to_string(rank), std::string("--group-store"), store, std::string("--group-timeout"),
          std::string("20")}) {
      cmd += " '" + a + "'";
    }
    auto p = Subprocess::Spawn({"/bin/sh", "-c", cmd + " 2>'" + err_log + "'"}, true);
    EXPECT_TRUE(p.ok()) << p.status().message();
    if (!p.ok()) return nullptr;
    return std::make_unique<testing::JsonProcess>(std::move(p).value());
  }

  // Rank 0, then rank 1 at the port rank 0's "group" record names.
  bool StartBoth() {
    rank0_ = StartRank(0, "127.0.0.1:0", dir_.path() + "/rank0.err");
    if (!rank0_) return false;
    if (!rank0_->WaitFor([](const nlohmann::json& l) { return l.value("event", "") == "group"; },
                         std::chrono::seconds(30))) {
      ADD_FAILURE() << "rank 0 printed no group record: "
                    << ReadFileBytes(dir_.path() + "/rank0.err");
      return false;
    }
    const int port = rank0_->last().value("store_port", 0);
    EXPECT_GT(port, 0);
    rank1_ = StartRank(1, "127.0.0.1:" + std::to_string(port), dir_.path() + "/rank1.err");
    return rank1_ != nullptr;
  }

  std::unique_ptr<testing::JsonProcess> StartActor(int id, int max_steps) {
    auto p = Subprocess::Spawn(
        {testing::ActorBinary(), "--config", exp_, "--run", run_, "--actor-id", std::to_string(id),
         "--domain", domain_, "--max-steps", std::to_string(max_steps), "--json"},
        true);
    EXPECT_TRUE(p.ok()) << p.status().message();
    if (!p.ok()) return nullptr;
    return std::make_unique<testing::JsonProcess>(std::move(p).value());
  }

  std::string err(int rank) const {
    return ReadFileBytes(dir_.path() + "/rank" + std::to_string(rank) + ".err");
  }

  testing::JsonProcess& rank(int r) { return r == 0 ? *rank0_ : *rank1_; }

 private:
  testing::TempDir dir_;
  const std::string run_;
  const std::string domain_ = std::to_string(testing::TestDomain());
  std::string exp_;
  std::unique_ptr<testing::JsonProcess> rank0_, rank1_;
};

bool IsFinal(const nlohmann::json& l) { return l.value("event", "") == "final"; }

TEST(LearnerGroupProcessTest, TwoRanksTrainOneSetOfNetworksEachOnItsOwnActorsShard) {
  LearnerGroupRun g;
  ASSERT_TRUE(g.StartBoth());
  // Actor 1 feeds rank 1, actor 2 rank 0 (actor id mod 2).
  auto a1 = g.StartActor(1, 8000), a2 = g.StartActor(2, 8000);
  ASSERT_TRUE(a1 && a2);
  // Each actor finishes once its own rank acknowledged all it sent.
  EXPECT_EQ(a1->Finish(), 0);
  EXPECT_EQ(a2->Finish(), 0);
  EXPECT_EQ(testing::JsonField(a1->last(), "transitions_sent"), 8000);
  EXPECT_EQ(testing::JsonField(a2->last(), "transitions_sent"), 8000);
  EXPECT_GT(testing::JsonField(a1->last(), "policy_version"), 0)
      << "actor 1 never acted on the group's weights";
  for (int r = 0; r < 2; ++r) {
    ASSERT_TRUE(g.rank(r).WaitFor(
        [](const nlohmann::json& l) {
          return testing::JsonField(l, "transitions") >= 8000 &&
                 testing::JsonField(l, "updates") >= 200;
        },
        std::chrono::seconds(60)))
        << "rank " << r << " did not reach 8000 transitions and 200 updates: " << g.err(r);
    const nlohmann::json& l = g.rank(r).last();
    EXPECT_EQ(l.value("rank", -1), r);
    EXPECT_EQ(l.value("world_size", 0), 2);
    // Its own shard's actor only, every transition of it.
    const uint32_t own = r == 0 ? 2 : 1, other = r == 0 ? 1 : 2;
    EXPECT_EQ(testing::JsonField(testing::ActorIngest(l, own), "transitions"), 8000) << l.dump();
    EXPECT_TRUE(testing::ActorIngest(l, other).empty()) << l.dump();
  }
  // A stop asked of rank 0 alone stops both at the same update.
  g.rank(0).Signal(SIGTERM);
  ASSERT_TRUE(g.rank(0).WaitFor(IsFinal, std::chrono::seconds(60))) << g.err(0);
  ASSERT_TRUE(g.rank(1).WaitFor(IsFinal, std::chrono::seconds(60))) << g.err(1);
  const double updates = testing::JsonField(g.rank(0).last(), "updates");
  EXPECT_EQ(testing::JsonField(g.rank(1).last(), "updates"), updates);
  EXPECT_EQ(g.rank(0).Finish(), 0) << g.err(0);
  EXPECT_EQ(g.rank(1).Finish(), 0) << g.err(1);
  // The same networks, bit for bit: rank 1's policy file equals rank 0's.
  const std::string p0 = ReadFileBytes(g.run_dir() + "/policy.pb");
  ASSERT_FALSE(p0.empty());
  EXPECT_TRUE(p0 == ReadFileBytes(g.run_dir() + "/rank-1/policy.pb"))
      << "the ranks' policies differ after " << updates << " updates";
  // Each rank checkpointed its own shard at the same update count.
  const std::string m0 = ReadFileBytes(g.run_dir() + "/checkpoint/manifest.textproto");
  const std::string m1 = ReadFileBytes(g.run_dir() + "/rank-1/checkpoint/manifest.textproto");
  const std::string at = "updates: " + std::to_string(static_cast<int64_t>(updates)) + "\n";
  EXPECT_NE(m0.find(at), std::string::npos) << m0;
  EXPECT_NE(m1.find(at), std::string::npos) << m1;
}

TEST(LearnerGroupProcessTest, AKilledRankStopsTheOtherWithinSecondsWithOneLine) {
  LearnerGroupRun g;
  ASSERT_TRUE(g.StartBoth());
  auto a1 = g.StartActor(1, 0), a2 = g.StartActor(2, 0);
  ASSERT_TRUE(a1 && a2);
  ASSERT_TRUE(g.rank(0).WaitFor(
      [](const nlohmann::json& l) { return testing::JsonField(l, "updates") >= 50; },
      std::chrono::seconds(60)))
      << g.err(0);
  g.rank(1).Signal(SIGKILL);
  // The next all-reduce fails at once (the peer's connections closed): rank 0 exits with
  // an error, well inside its 20 s timeout.
  const auto start = std::chrono::steady_clock::now();
  EXPECT_NE(g.rank(0).Finish(), 0);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(25));
  const std::string err = g.err(0);
  EXPECT_NE(err.find("learner group: rank 0 of 2: "), std::string::npos) << err;
  EXPECT_NE(err.find("failed"), std::string::npos) << err;
  g.rank(1).Finish();
  a1->Signal(SIGTERM);
  a2->Signal(SIGTERM);
  EXPECT_EQ(a1->Finish(), 0);
  EXPECT_EQ(a2->Finish(), 0);
}

// The pid of the flotilla-learner whose arguments include `rank` and `run_dir` (0: none).
pid_t FindRank(int rank, const std::string& run_dir) {
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = ReadFileBytes(e.path().string() + "/cmdline");
    std::vector<std::string> args;
    for (size_t at = 0; at < cmd.size();) {
      const size_t end = cmd.find('\0', at);
      args.push_back(cmd.substr(at, end - at));
      at = end == std::string::npos ? cmd.size() : end + 1;
    }
    bool learner = false, has_rank = false, has_dir = false;
    for (size_t i = 0; i < args.size(); ++i) {
      if (args[i].find("flotilla-learner") != std::string::npos) learner = true;
      if (args[i] == "--rank" && i + 1 < args.size() && args[i + 1] == std::to_string(rank)) {
        has_rank = true;
      }
      if (args[i] == run_dir) has_dir = true;
    }
    if (learner && has_rank && has_dir) return static_cast<pid_t>(std::stoi(name));
  }
  return 0;
}

// `flotilla train --learners 2` on an experiment of one learner: a curriculum stage, then
// the final scenario from its networks, every rank ending with rank 0's networks.
TEST(LearnerGroupProcessTest, TrainWithTwoLearnersRunsAStageThenTheFinalScenario) {
  testing::TempDir dir;
  const std::string paper =
      std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/paper_2usv.textproto";
  const std::string exp = testing::WriteSmallExperiment(dir.path() + "/experiment.textproto",
                                                        "group_train", "eval_every: 100");
  std::ofstream(exp, std::ios::app)
      << "curriculum { scenario_file: \"" << paper << "\" max_updates: 120 }\n";
  const std::string run_dir = dir.path() + "/run";
  auto train = Subprocess::Spawn({testing::FlotillaBinary(), "train", "--config", exp, "--learners",
                                  "2", "--max-updates", "150", "--run-dir", run_dir},
                                 true);
  ASSERT_TRUE(train.ok());
  const std::string out = train.value().ReadAll();
  ASSERT_EQ(train.value().Wait(), 0) << out;
  EXPECT_NE(out.find("2 learners (one data-parallel group)"), std::string::npos) << out;
  EXPECT_NE(out.find("promoted at update 120"), std::string::npos) << out;
  for (const std::string& d : {run_dir + "/stage-1-paper_2usv", run_dir}) {
    const std::string p0 = ReadFileBytes(d + "/policy.pb");
    ASSERT_FALSE(p0.empty()) << d;
    EXPECT_TRUE(p0 == ReadFileBytes(d + "/rank-1/policy.pb"))
        << d << ": the ranks' policies differ";
    EXPECT_FALSE(ReadFileBytes(d + "/learner-rank-1.log").empty()) << d;
  }
}

// A rank killed by a signal mid-run: `flotilla train` resumes the whole group from its
// checkpoints, and the run ends normally.
TEST(LearnerGroupProcessTest, TrainResumesTheGroupWhenARankIsKilled) {
  testing::TempDir dir;
  const std::string exp =
      testing::WriteSmallExperiment(dir.path() + "/experiment.textproto", "group_kill",
                                    "replicas: 2 eval_every: 100 checkpoint_every: 0");
  const std::string run_dir = dir.path() + "/run";
  // Its log lines (stderr) with its progress, for the restart's one line.
  auto train = Subprocess::Spawn({"/bin/sh", "-c",
                                  "exec '" + testing::FlotillaBinary() + "' train --config '" +
                                      exp + "' --max-updates 600 --run-dir '" + run_dir + "' 2>&1"},
                                 true);
  ASSERT_TRUE(train.ok());
  // Rank 1 is killed once it trained 50 updates past its first checkpoint (update 0: with
  // checkpoint_every 0 every rank resumes from that one and its journal).
  const std::string log = run_dir + "/learner-rank-1.log";
  auto trained = [&] {
    std::istringstream lines(ReadFileBytes(log));
    for (std::string line; std::getline(lines, line);) {
      const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_object() && testing::JsonField(j, "updates") >= 50) return true;
    }
    return false;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!trained() && std::chrono::steady_clock::now() < deadline) {
    train.value().ReadLine(std::chrono::milliseconds(200));  // drains its progress meanwhile
  }
  ASSERT_TRUE(trained()) << ReadFileBytes(log);
  const pid_t rank1 = FindRank(1, run_dir);
  ASSERT_GT(rank1, 0) << "no rank 1 process found";
  ASSERT_EQ(kill(rank1, SIGKILL), 0);
  const std::string out = train.value().ReadAll();
  ASSERT_EQ(train.value().Wait(), 0) << out;
  EXPECT_NE(out.find("a learner rank died by SIGKILL"), std::string::npos) << out;
  EXPECT_NE(out.find("learner restarts: 1"), std::string::npos) << out;
  EXPECT_TRUE(ReadFileBytes(run_dir + "/policy.pb") ==
              ReadFileBytes(run_dir + "/rank-1/policy.pb"));
}

// Ranks that resume from checkpoints of different updates (rank 1 killed while rank 0
// finished a checkpoint): rank 1 takes rank 0's networks and the group trains on.
TEST(LearnerGroupProcessTest, ARankResumedFromAnOlderCheckpointTakesRankZerosNetworks) {
  testing::TempDir dir;
  const std::string exp =
      testing::WriteSmallExperiment(dir.path() + "/experiment.textproto", "group_align",
                                    "replicas: 2 eval_every: 100 checkpoint_every: 0");
  const std::string run_dir = dir.path() + "/run";
  // Its output with the ranks' log lines (stderr).
  auto train = [&](int max_updates, bool resume) {
    auto p =
        Subprocess::Spawn({"/bin/sh", "-c",
                           "exec '" + testing::FlotillaBinary() + "' train --config '" + exp +
                               "' --max-updates " + std::to_string(max_updates) + " --run-dir '" +
                               run_dir + "'" + (resume ? " --resume" : "") + " 2>&1"},
                          true);
    EXPECT_TRUE(p.ok());
    if (!p.ok()) return std::string();
    const std::string out = p.value().ReadAll();
    EXPECT_EQ(p.value().Wait(), 0) << out;
    return out;
  };
  train(100, false);
  // Rank 1's folder (checkpoint and journal) as of update 100.
  const std::string older = dir.path() + "/rank-1-at-100";
  std::filesystem::copy(run_dir + "/rank-1", older, std::filesystem::copy_options::recursive);
  train(200, true);
  std::filesystem::remove_all(run_dir + "/rank-1");
  std::filesystem::copy(older, run_dir + "/rank-1", std::filesystem::copy_options::recursive);
  const std::string out = train(300, true);
  EXPECT_NE(out.find("rank 1 resumed at update 100, rank 0 at 200"), std::string::npos) << out;
  EXPECT_TRUE(ReadFileBytes(run_dir + "/policy.pb") == ReadFileBytes(run_dir + "/rank-1/policy.pb"))
      << "the ranks' policies differ: " << out;
  for (const std::string& d : {run_dir, run_dir + "/rank-1"}) {
    const std::string m = ReadFileBytes(d + "/checkpoint/manifest.textproto");
    EXPECT_NE(m.find("updates: 300\n"), std::string::npos) << d << ": " << m;
  }
}

}  // namespace
}  // namespace flotilla
