// flotilla-learner and flotilla-actor processes on the loopback DDS configuration.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "common/subprocess.h"
#include "policy/policy_file.h"
#include "policy/random_policy.h"
#include "tests/support/dds_test_support.h"
#include "tests/support/json_process.h"
#include "tests/support/json_support.h"
#include "tests/support/small_experiment.h"

namespace flotilla {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

std::string WriteLearnerExperiment(const testing::TempDir& dir,
                                   const std::string& learner_fields = "") {
  return testing::WriteSmallExperiment(dir.path() + "/experiment.textproto", "test",
                                       "eval_every: 100 " + learner_fields);
}

TEST(LearnerProcessTest, TrainsOnTwoActorsWithEveryTransitionCountedOnBothSides) {
  testing::TempDir dir;
  const std::string exp = WriteLearnerExperiment(dir);
  const std::string run = testing::UniqueRun("learner");
  const std::string domain = std::to_string(testing::TestDomain());
  // Every process's output is read as it comes (testing::JsonProcess): the actors finish
  // only once the learner acknowledged everything, which a learner blocked on a full pipe
  // would not.
  auto learner_p = Subprocess::Spawn(
      {std::string(FLOTILLA_BINARY_DIR) + "/bin/flotilla-learner", "--config", exp, "--run", run,
       "--run-dir", dir.path() + "/run", "--domain", domain, "--json"},
      true);
  ASSERT_TRUE(learner_p.ok()) << learner_p.status().message();
  testing::JsonProcess learner(std::move(learner_p).value());
  std::vector<std::unique_ptr<testing::JsonProcess>> actors;
  for (int a = 1; a <= 2; ++a) {
    auto p =
        Subprocess::Spawn({testing::ActorBinary(), "--config", exp, "--run", run, "--actor-id",
                           std::to_string(a), "--domain", domain, "--max-steps", "8000", "--json"},
                          true);
    ASSERT_TRUE(p.ok()) << p.status().message();
    actors.push_back(std::make_unique<testing::JsonProcess>(std::move(p).value()));
  }
  // The actors stop after 8000 env steps each (1000 warm-up, the rest on the learner's
  // policies), having had everything acknowledged.
  double sent = 0, newest_version = 0;
  for (auto& a : actors) {
    EXPECT_EQ(a->Finish(), 0);
    const nlohmann::json& last = a->last();
    sent += testing::JsonField(last, "transitions_sent");
    newest_version = std::max(newest_version, testing::JsonField(last, "policy_version"));
    EXPECT_EQ(testing::JsonField(last, "transitions_dropped"), 0);
  }
  EXPECT_EQ(sent, 16000);
  EXPECT_GT(newest_version, 0) << "the actors never acted on a trained policy";
  // The learner has received every one of them and keeps training.
  ASSERT_TRUE(learner.WaitFor(
      [](const nlohmann::json& l) {
        return testing::JsonField(l, "transitions") >= 16000 &&
               testing::JsonField(l, "updates") >= 300;
      },
      std::chrono::seconds(30)))
      << "the learner did not reach 16000 transitions and 300 updates";
  EXPECT_EQ(testing::JsonField(learner.last(), "transitions"), 16000);
  EXPECT_EQ(testing::JsonField(learner.last(), "gaps"), 0);
  EXPECT_EQ(testing::JsonField(learner.last(), "rejected"), 0);
  learner.Signal(SIGTERM);
  EXPECT_TRUE(
      learner.WaitFor([](const nlohmann::json& l) { return l.value("event", "") == "final"; },
                      std::chrono::seconds(30)));
  EXPECT_EQ(learner.Finish(), 0);
  // What it leaves behind: a loadable policy and a metrics file with a header and rows.
  policy::PolicyMeta meta;
  auto policy = policy::LoadPolicy(dir.path() + "/run/policy.pb", &meta);
  ASSERT_TRUE(policy.ok()) << policy.status().message();
  EXPECT_EQ(policy.value().agents.size(), 2u);
  EXPECT_EQ(meta.scenario_name, "paper_2usv");
  std::ifstream metrics(dir.path() + "/run/metrics.csv");
  std::string header, row;
  std::getline(metrics, header);
  EXPECT_EQ(header.rfind("wall_s,env_transitions,updates", 0), 0u);
  EXPECT_TRUE(static_cast<bool>(std::getline(metrics, row)));
}

std::string LearnerBinary() { return std::string(FLOTILLA_BINARY_DIR) + "/bin/flotilla-learner"; }

// The learner with `args`, quoted for /bin/sh -c.
std::string LearnerCommand(const std::vector<std::string>& args) {
  std::string cmd = LearnerBinary();
  for (const std::string& a : args) cmd += " '" + a + "'";
  return cmd;
}

// Runs a learner to its end with stderr folded into stdout; returns (exit code, output).
std::pair<int, std::string> RunLearner(const std::vector<std::string>& args) {
  auto p = Subprocess::Spawn({"/bin/sh", "-c", LearnerCommand(args) + " 2>&1"}, true);
  if (!p.ok()) return {-1, p.status().message()};
  std::string out = p.value().ReadAll();
  return {p.value().Wait(), out};
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// A learner whose stdout and stderr go to `log`: a test that waits on another process
// meanwhile must not leave it blocked on a full pipe (its status, acks included, would stop).
Result<Subprocess> SpawnLearnerLoggedTo(const std::vector<std::string>& args,
                                        const std::string& log) {
  return Subprocess::Spawn(
      {"/bin/sh", "-c", "exec " + LearnerCommand(args) + " >'" + log + "' 2>&1"}, false);
}

// The end of a log, for a failure message.
std::string Tail(const std::string& path, size_t bytes = 3000) {
  const std::string all = ReadFile(path);
  return all.size() <= bytes ? all : all.substr(all.size() - bytes);
}

TEST(LearnerProcessTest, AStoppedRunResumesFromItsCheckpointWithTheSameUpdateCountAndVersion) {
  testing::TempDir dir;
  const std::string exp = WriteLearnerExperiment(dir, "checkpoint_every: 100");
  const std::string run = testing::UniqueRun("resume");
  const std::string run_dir = dir.path() + "/run";
  const std::string domain = std::to_string(testing::TestDomain());
  // One actor feeds both learner lives.
  auto actor = Subprocess::Spawn({testing::ActorBinary(), "--config", exp, "--run", run,
                                  "--actor-id", "1", "--domain", domain, "--json"},
                                 true);
  ASSERT_TRUE(actor.ok()) << actor.status().message();
  const std::vector<std::string> common = {"--config", exp,        "--run", run,     "--run-dir",
                                           run_dir,    "--domain", domain,  "--json"};
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.begin(), common.begin(), common.end());
    return extra;
  };
  auto [first_code, first] = RunLearner(with({"--max-updates", "200"}));
  ASSERT_EQ(first_code, 0) << first;
  const std::string manifest = ReadFile(run_dir + "/checkpoint/manifest.textproto");
  EXPECT_NE(manifest.find("updates: 200"), std::string::npos) << manifest;
  EXPECT_NE(manifest.find("policy_version: 200"), std::string::npos) << manifest;
  EXPECT_NE(manifest.find("replay {"), std::string::npos) << manifest;

  // Starting over in the same folder would lose the run: refused, pointing at --resume.
  auto [again_code, again] = RunLearner(with({"--max-updates", "300"}));
  EXPECT_EQ(again_code, 2);
  EXPECT_NE(again.find("--resume"), std::string::npos) << again;

  auto [second_code, second] = RunLearner(with({"--resume", "--max-updates", "300"}));
  ASSERT_EQ(second_code, 0) << second;
  // It starts where the first life stopped, replay table included.
  const size_t at = second.find("{\"event\":\"resumed\"");
  ASSERT_NE(at, std::string::npos) << second;
  const std::string resumed = second.substr(at, second.find('\n', at) - at);
  EXPECT_EQ(testing::JsonField(resumed, "updates"), 200) << resumed;
  EXPECT_EQ(testing::JsonField(resumed, "policy_version"), 200) << resumed;
  EXPECT_GE(testing::JsonField(resumed, "replay_size"), 1000) << resumed;
  const std::string final_line = second.substr(second.rfind("{\"event\":\"final\""));
  EXPECT_EQ(testing::JsonField(final_line, "updates"), 300);
  EXPECT_EQ(testing::JsonField(final_line, "policy_version"), 300);
  // The transitions of both lives are counted together: the second starts from the count
  // its checkpoint recorded (those that arrived after it, before the first life ended, are
  // not in its replay table either) and adds its own.
  const size_t tr = manifest.find("transitions_received: ");
  ASSERT_NE(tr, std::string::npos) << manifest;
  const double checkpointed = std::atof(manifest.c_str() + tr + 22);
  EXPECT_GE(checkpointed, 1000) << manifest;
  // (At the resumed event, the first thing the second life reports, its own ingest has
  // barely matched the actor: a count from zero would be far below the checkpoint's.)
  EXPECT_GE(testing::JsonField(resumed, "transitions"), checkpointed) << resumed;
  EXPECT_GE(testing::JsonField(final_line, "transitions"),
            testing::JsonField(resumed, "transitions"))
      << final_line;
  actor.value().Signal(SIGTERM);
  EXPECT_EQ(actor.value().Wait(), 0);

  // A damaged checkpoint is refused naming the file, and nothing runs.
  std::string trainer_file;
  for (const auto& e : std::filesystem::directory_iterator(run_dir + "/checkpoint")) {
    if (e.path().filename().string().rfind("trainer-", 0) == 0) trainer_file = e.path().string();
  }
  std::string bytes = ReadFile(trainer_file);
  bytes.resize(bytes.size() / 2);
  std::ofstream(trainer_file, std::ios::binary | std::ios::trunc) << bytes;
  auto [bad_code, bad] = RunLearner(with({"--resume", "--max-updates", "400"}));
  EXPECT_EQ(bad_code, 2);
  EXPECT_NE(bad.find(trainer_file), std::string::npos) << bad;
  // So is a warm start from it, and from a folder that never held a run.
  const std::vector<std::string> fresh = {
      "--config", exp, "--run", run, "--run-dir", dir.path() + "/other", "--domain", domain};
  auto warm = fresh;
  warm.insert(warm.end(), {"--init-from", run_dir});
  auto [warm_code, warm_out] = RunLearner(warm);
  EXPECT_EQ(warm_code, 2);
  EXPECT_NE(warm_out.find(trainer_file), std::string::npos) << warm_out;
  auto nowhere = fresh;
  nowhere.insert(nowhere.end(), {"--init-from", dir.path() + "/nowhere"});
  auto [nowhere_code, nowhere_out] = RunLearner(nowhere);
  EXPECT_EQ(nowhere_code, 2);
  EXPECT_NE(nowhere_out.find("nowhere/checkpoint/manifest.textproto"), std::string::npos)
      << nowhere_out;
}

// A small tmpfs mounted over a folder for the test's life (root only): a disk that fills up.
class SmallDisk {
 public:
  SmallDisk(const std::string& dir, const std::string& size) : dir_(dir) {
    std::filesystem::create_directories(dir);
    auto p =
        Subprocess::Spawn({"/bin/mount", "-t", "tmpfs", "-o", "size=" + size, "tmpfs", dir}, false);
    mounted_ = p.ok() && p.value().Wait() == 0;
  }
  ~SmallDisk() {
    if (!mounted_) return;
    auto p = Subprocess::Spawn({"/bin/umount", dir_}, false);
    if (p.ok()) p.value().Wait();
  }
  bool mounted() const { return mounted_; }

 private:
  std::string dir_;
  bool mounted_ = false;
};

TEST(LearnerProcessTest, ACheckpointThatCannotBeWrittenIsReportedAndTheRunGoesOn) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to mount a small tmpfs";
  testing::TempDir dir;
  // Without the replay table a checkpoint is the trainer's file alone (311 KB for these
  // networks): the first fits in 512 KB, the second does not while the first is kept.
  const std::string exp =
      WriteLearnerExperiment(dir, "checkpoint_every: 100 checkpoint_replay: false");
  const std::string run = testing::UniqueRun("full-disk");
  const std::string run_dir = dir.path() + "/run";
  const std::string domain = std::to_string(testing::TestDomain());
  SmallDisk disk(run_dir + "/checkpoint", "512k");
  ASSERT_TRUE(disk.mounted()) << "mount -t tmpfs failed";
  auto actor = Subprocess::Spawn({testing::ActorBinary(), "--config", exp, "--run", run,
                                  "--actor-id", "1", "--domain", domain, "--json"},
                                 true);
  ASSERT_TRUE(actor.ok()) << actor.status().message();
  auto spawned = Subprocess::Spawn({LearnerBinary(), "--config", exp, "--run", run, "--run-dir",
                                    run_dir, "--domain", domain, "--json"},
                                   true);
  ASSERT_TRUE(spawned.ok()) << spawned.status().message();
  testing::JsonProcess learner(std::move(spawned).value());
  ASSERT_TRUE(learner.WaitFor(
      [](const nlohmann::json& l) { return l.value("event", "") == "checkpoint_failed"; },
      std::chrono::seconds(120)))
      << learner.last().dump();
  const nlohmann::json failed = learner.last();
  const int64_t kept = failed.value("kept_updates", int64_t{0});
  EXPECT_EQ(kept, 100) << failed.dump();
  EXPECT_NE(failed.value("error", "").find(run_dir + "/checkpoint/"), std::string::npos)
      << failed.dump();
  // Training goes on past the failed checkpoint.
  const int64_t failed_at = failed.value("updates", int64_t{0});
  EXPECT_TRUE(learner.WaitFor(
      [&](const nlohmann::json& l) { return l.value("updates", int64_t{0}) >= failed_at + 150; },
      std::chrono::seconds(60)))
      << learner.last().dump();
  learner.Signal(SIGTERM);
  learner.Finish();  // its final checkpoint may fail too: reported, exit code not 0
  actor.value().Signal(SIGTERM);
  actor.value().Wait();

  // The checkpoint that was kept is complete: a run resumed from a copy of it starts there.
  const std::string copy = dir.path() + "/copy";
  std::filesystem::create_directories(copy);
  std::filesystem::copy(run_dir + "/checkpoint", copy + "/checkpoint");
  // (Without an actor it trains on its restored table for a few seconds, then stops.)
  auto [code, out] = RunLearner({"--config", exp, "--run", run + "-b", "--run-dir", copy,
                                 "--domain", domain, "--json", "--resume", "--minutes", "0.05"});
  EXPECT_EQ(code, 0) << out;
  const size_t at = out.find("{\"event\":\"resumed\"");
  ASSERT_NE(at, std::string::npos) << out;
  const std::string resumed = out.substr(at, out.find('\n', at) - at);
  // The kept checkpoint, or a later one if the final checkpoint at SIGTERM still fitted.
  EXPECT_GE(testing::JsonField(resumed, "updates"), kept) << resumed;
}

// Actor 1 of `run`, its --json status read as it comes.
Subprocess StartActor1(const std::string& exp, const std::string& run, const std::string& domain) {
  auto a = Subprocess::Spawn({testing::ActorBinary(), "--config", exp, "--run", run, "--actor-id",
                              "1", "--domain", domain, "--json"},
                             true);
  if (!a.ok()) ADD_FAILURE() << a.status().message();
  return std::move(a).value();
}

// The journal on a full disk: appends fail, the learner says so once and stops
// acknowledging (the actor keeps its batches), and training goes on.
TEST(LearnerProcessTest, AJournalThatCannotBeWrittenStopsTheAcknowledgementsNotTheRun) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to mount a small tmpfs";
  testing::TempDir dir;
  const std::string exp = WriteLearnerExperiment(dir, "checkpoint_every: 1000000");
  const std::string run = testing::UniqueRun("full-journal");
  const std::string run_dir = dir.path() + "/run";
  const std::string domain = std::to_string(testing::TestDomain());
  // The first checkpoint (trainer 311 KB, an empty table) fits; the journal fills the rest.
  SmallDisk disk(run_dir + "/checkpoint", "512k");
  ASSERT_TRUE(disk.mounted()) << "mount -t tmpfs failed";
  auto spawned = Subprocess::Spawn(
      {"/bin/sh", "-c",
       "exec " + LearnerBinary() + " --config '" + exp + "' --run " + run + " --run-dir '" +
           run_dir + "' --domain " + domain + " --json 2>'" + dir.path() + "/learner.err'"},
      true);
  ASSERT_TRUE(spawned.ok()) << spawned.status().message();
  testing::JsonProcess learner(std::move(spawned).value());
  testing::JsonProcess actor(StartActor1(exp, run, domain));
  ASSERT_TRUE(actor.WaitFor(
      [](const nlohmann::json& s) {
        return testing::U(s, "transitions_sent") >= testing::U(s, "transitions_acked") + 8000;
      },
      std::chrono::seconds(90)))
      << actor.last().dump();
  EXPECT_LT(testing::U(actor.last(), "transitions_acked"), 4000u) << actor.last().dump();
  EXPECT_TRUE(
      learner.WaitFor([](const nlohmann::json& l) { return l.value("updates", int64_t{0}) >= 300; },
                      std::chrono::seconds(60)))
      << learner.last().dump();
  learner.Signal(SIGTERM);
  learner.Finish();  // its final checkpoint does not fit either: reported, exit code not 0
  actor.Signal(SIGTERM);
  actor.Finish();
  const std::string err = ReadFile(dir.path() + "/learner.err");
  EXPECT_NE(err.find("cannot append to the ingest journal"), std::string::npos) << err;
  EXPECT_NE(err.find("acknowledgements stop"), std::string::npos) << err;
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

// Exit codes follow the kind of failure: 2 for what the user must fix (a config), 1 for work
// that failed (here the run folder cannot be created), each with one line naming it.
TEST(LearnerProcessTest, ExitCodesSayWhetherTheInputOrTheWorkFailed) {
  testing::TempDir dir;
  const std::string exp = WriteLearnerExperiment(dir);
  const std::string domain = std::to_string(testing::TestDomain());
  const std::string bad = dir.path() + "/bad.textproto";
  std::ofstream(bad) << "scenario_file: \"x.textproto\"\nlearner { trainer { gamma: 2 } }\n";
  auto [bad_code, bad_out] = RunLearner(
      {"--config", bad, "--run", "r", "--run-dir", dir.path() + "/run", "--domain", domain});
  EXPECT_EQ(bad_code, 2) << bad_out;
  EXPECT_NE(bad_out.find("flotilla-learner: error: " + bad + ":2: learner.trainer.gamma"),
            std::string::npos)
      << bad_out;
  std::ofstream(dir.path() + "/file") << "a file, not a folder";
  auto [io_code, io_out] =
      RunLearner({"--config", exp, "--run", "r", "--run-dir", dir.path() + "/file/run", "--domain",
                  domain, "--max-updates", "1"});
  EXPECT_EQ(io_code, 1) << io_out;
  EXPECT_NE(io_out.find("cannot create run directory"), std::string::npos) << io_out;
}

// A curriculum: flotilla train runs the stage (promoted at its max_updates), then the final
// scenario from the stage's networks, each in its own folder, with the stage named in the
// output.
TEST(LearnerProcessTest, TrainRunsACurriculumStageThenTheFinalScenarioFromItsNetworks) {
  testing::TempDir dir;
  const std::string fixed = WriteLearnerExperiment(dir);
  std::ofstream(fixed, std::ios::app)
      << "curriculum { scenario_file: \"" << FLOTILLA_SOURCE_DIR
      << "/deploy/configs/paper_2usv.textproto\" max_updates: 120 }\n";
  const std::string run_dir = dir.path() + "/run";
  auto train = Subprocess::Spawn({testing::FlotillaBinary(), "train", "--config", fixed,
                                  "--max-updates", "150", "--run-dir", run_dir},
                                 true);
  ASSERT_TRUE(train.ok());
  const std::string out = train.value().ReadAll();
  ASSERT_EQ(train.value().Wait(), 0) << out;
  EXPECT_NE(out.find("stage 1/2 (paper_2usv) promoted at update 120: reached max_updates 120"),
            std::string::npos)
      << out;
  EXPECT_TRUE(std::filesystem::exists(run_dir + "/stage-1-paper_2usv/promoted"));
  EXPECT_TRUE(std::filesystem::exists(run_dir + "/stage-1-paper_2usv/policy.pb"));
  EXPECT_TRUE(std::filesystem::exists(run_dir + "/policy.pb"));
  std::ifstream final_metrics(run_dir + "/metrics.csv");
  EXPECT_TRUE(final_metrics.good());
}

// One USV that starts inside its target area: every evaluation episode succeeds at its
// first step, so a stage with a promotion rule is promoted at its first evaluation.
std::string WriteTrivialScenario(const testing::TempDir& dir) {
  const std::string path = dir.path() + "/trivial.textproto";
  std::ofstream(path) << "name: \"trivial\"\nnum_usvs: 1\nstart_jitter: 0\n"
                      << "targets { x: 0 y: 0 }\ntarget_size: 0.5\nend_on_success: true\n"
                      << "max_steps: 20\n";
  return path;
}

// Two stage ends while the actors stream: the first promoted by its rule (the supervisor
// asks the learner to stop), the second at its max_updates (the learner ends itself), then
// the final scenario. A learner whose shutdown corrupted its heap died by SIGABRT here.
TEST(LearnerProcessTest, TrainPromotesTwoCurriculumStagesAndEveryLearnerEndsCleanly) {
  testing::TempDir dir;
  const std::string scenario = WriteTrivialScenario(dir);
  const std::string exp = dir.path() + "/experiment.textproto";
  std::ofstream(exp) << "name: \"stages\"\nscenario_file: \"" << scenario << "\"\n"
                     << "actor { envs: 16 max_env_steps_per_s: 4000 "
                     << "exploration { warmup_steps: 500 } }\n"
                     << "policy { hidden: 16 }\n"
                     << "learner { min_size_to_sample: 500 trainer { batch_size: 32 } "
                     << "eval_every: 50 eval_episodes: 10 publish_every: 10 }\n"
                     << "curriculum { scenario_file: \"" << scenario << "\" "
                     << "promote_success: 0.5 promote_evals: 1 max_updates: 100000 }\n"
                     << "curriculum { scenario_file: \"" << scenario << "\" max_updates: 120 }\n";
  const std::string run_dir = dir.path() + "/run";
  auto train = Subprocess::Spawn({"/bin/sh", "-c",
                                  testing::FlotillaBinary() + " train --config '" + exp +
                                      "' --max-updates 60 --run-dir '" + run_dir + "' 2>&1"},
                                 true);
  ASSERT_TRUE(train.ok());
  const std::string out = train.value().ReadAll();
  ASSERT_EQ(train.value().Wait(), 0) << out;
  // Promoted by its first evaluation (update 50); the learner's last record, after the stop
  // reached it, names the update count.
  const size_t promoted = out.find("stage 1/3 (trivial) promoted at update ");
  ASSERT_NE(promoted, std::string::npos) << out;
  EXPECT_EQ(out.find(": evaluation success >= 0.5 in 1 evaluation(s) in a row", promoted),
            out.find(':', promoted))
      << out;
  EXPECT_NE(out.find("stage 2/3 (trivial) promoted at update 120: reached max_updates 120"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("learner restarts: 0"), std::string::npos) << out;
  EXPECT_EQ(out.find("died by"), std::string::npos) << out;
  for (const char* stage : {"/stage-1-trivial", "/stage-2-trivial"}) {
    EXPECT_TRUE(std::filesystem::exists(run_dir + stage + "/promoted")) << stage;
    EXPECT_TRUE(std::filesystem::exists(run_dir + stage + "/policy.pb")) << stage;
  }
  EXPECT_TRUE(std::filesystem::exists(run_dir + "/policy.pb"));
}

// Fleets of 2, 3 and 4 USVs in one run (mixed_2_4usv, padded to 4 rows) train one shared
// actor through the real processes; its policy.pb then acts in a fleet of 2 and one of 8.
// The set-based actor end to end: flotilla train with policy.attention on the drawn-layout
// mix, the learner's export (last weights and target actor) run by flotilla eval at K = 3 and
// K = 7 (a fleet it never trained on), and a scenario whose slots differ refused.
TEST(LearnerProcessTest, AnAttentionPolicyTrainedOnAMixActsInFleetsOfAnySize) {
  testing::TempDir dir;
  const std::string configs = std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/";
  const std::string exp = dir.path() + "/experiment.textproto";
  std::ofstream(exp) << "name: \"attention\"\n"
                     << "scenario_file: \"" << configs
                     << "any_fleet/stage1_2_4usv_open.textproto\"\n"
                     << "actor { envs: 6 max_env_steps_per_s: 3000 "
                     << "exploration { warmup_steps: 300 } }\n"
                     << "policy { hidden: 16 shared: true attention: 8 }\n"
                     << "learner { min_size_to_sample: 500 trainer { batch_size: 32 "
                     << "twin_critics: true target_noise: 0.2 policy_delay: 2 "
                     << "average_tau: 0.001 } "
                     << "eval_every: 50 eval_episodes: 6 publish_every: 10 "
                     << "validation_scenario_file: \"" << configs
                     << "any_fleet/corner_4usv.textproto\" }\n";
  const std::string run_dir = dir.path() + "/run";
  // The learner's log lines are on stderr.
  auto train = Subprocess::Spawn({"/bin/sh", "-c",
                                  testing::FlotillaBinary() + " train --config " + exp +
                                      " --max-updates 100 --run-dir " + run_dir + " 2>&1"},
                                 true);
  ASSERT_TRUE(train.ok());
  const std::string out = train.value().ReadAll();
  ASSERT_EQ(train.value().Wait(), 0) << out;
  EXPECT_NE(out.find("validation scenario 'any_fleet_corner_4usv'"), std::string::npos) << out;
  for (const char* file : {"/policy.pb", "/target_policy.pb", "/average_policy.pb"}) {
    auto policy = policy::LoadPolicy(run_dir + file, nullptr);
    ASSERT_TRUE(policy.ok()) << policy.status().message();
    ASSERT_EQ(policy.value().agents.size(), 1u);
    EXPECT_EQ(policy.value().agents[0][0].kind, DenseLayer::kSelf) << file;
    for (const char* fleet : {"paper_3usv", "paper_7usv"}) {
      auto eval = Subprocess::Spawn(
          {testing::FlotillaBinary(), "eval", "--policy", run_dir + file, "--config",
           configs + "any_fleet/" + fleet + ".textproto", "--episodes", "2", "--json"},
          true);
      ASSERT_TRUE(eval.ok());
      const std::string result = eval.value().ReadAll();
      EXPECT_EQ(eval.value().Wait(), 0) << fleet << ": " << result;
      EXPECT_NE(result.find("\"success_rate\""), std::string::npos) << result;
    }
  }
  // Same observation size, other slots (2 neighbours, 3 obstacles is 43 values: not 88, so
  // take a file with its own slot counts): refused, naming both.
  auto refused = Subprocess::Spawn(
      {"/bin/sh", "-c",
       testing::FlotillaBinary() + " eval --policy " + run_dir + "/policy.pb --config " + configs +
           "fleet_size/slots_3usv.textproto --episodes 1 2>&1"},
      true);
  ASSERT_TRUE(refused.ok());
  const std::string why = refused.value().ReadAll();
  EXPECT_EQ(refused.value().Wait(), 2) << why;
  EXPECT_NE(why.find("does not fit"), std::string::npos) << why;
}

TEST(LearnerProcessTest, AMixedFleetRunTrainsOneSharedPolicyThatActsInAnyFleet) {
  testing::TempDir dir;
  const std::string exp = dir.path() + "/experiment.textproto";
  std::ofstream(exp) << "name: \"mixed\"\n"
                     << "scenario_file: \"" << FLOTILLA_SOURCE_DIR
                     << "/deploy/configs/fleet_size/mixed_2_4usv.textproto\"\n"
                     << "actor { envs: 6 max_env_steps_per_s: 3000 "
                     << "exploration { warmup_steps: 300 } }\n"
                     << "policy { hidden: 16 shared: true }\n"
                     << "learner { min_size_to_sample: 500 threads: 2 trainer { batch_size: 32 } "
                     << "eval_every: 50 eval_episodes: 6 publish_every: 10 }\n";
  const std::string run_dir = dir.path() + "/run";
  auto train = Subprocess::Spawn({testing::FlotillaBinary(), "train", "--config", exp,
                                  "--max-updates", "120", "--run-dir", run_dir},
                                 true);
  ASSERT_TRUE(train.ok());
  const std::string out = train.value().ReadAll();
  ASSERT_EQ(train.value().Wait(), 0) << out;
  policy::PolicyMeta meta;
  auto policy = policy::LoadPolicy(run_dir + "/policy.pb", &meta);
  ASSERT_TRUE(policy.ok()) << policy.status().message();
  EXPECT_EQ(policy.value().agents.size(), 1u);  // one network for every USV
  EXPECT_EQ(meta.observation, "SLOTS");
  EXPECT_GE(meta.version, 120u);
  // The best of the run's evaluations (at 50, 100 and the final one) is kept beside it.
  policy::PolicyMeta best;
  ASSERT_TRUE(policy::LoadPolicy(run_dir + "/best_policy.pb", &best).ok());
  EXPECT_GE(best.eval_success_rate, 0.0);
  EXPECT_GE(best.eval_usv_collision_rate, 0.0);
  EXPECT_GE(best.version, 50u);
  EXPECT_LE(best.version, meta.version);
  EXPECT_NE(out.find("best:    " + run_dir + "/best_policy.pb"), std::string::npos) << out;
  for (const char* fleet : {"slots_2usv", "slots_8usv"}) {
    auto eval = Subprocess::Spawn(
        {testing::FlotillaBinary(), "eval", "--policy", run_dir + "/best_policy.pb", "--config",
         std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/fleet_size/" + fleet + ".textproto",
         "--episodes", "2", "--json"},
        true);
    ASSERT_TRUE(eval.ok());
    const std::string result = eval.value().ReadAll();
    EXPECT_EQ(eval.value().Wait(), 0) << fleet << ": " << result;
    EXPECT_NE(result.find("\"success_rate\""), std::string::npos) << result;
  }
  // A per-agent policy cannot act for a padded, mixed fleet: refused before anything starts.
  const std::string per_agent = dir.path() + "/per_agent.textproto";
  std::ifstream in(exp);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find(" shared: true"), 13, "");
  std::ofstream(per_agent) << text;
  auto refused =
      Subprocess::Spawn({"/bin/sh", "-c",
                         testing::FlotillaBinary() + " train --config '" + per_agent +
                             "' --max-updates 10 --run-dir '" + dir.path() + "/run2' 2>&1"},
                        true);
  ASSERT_TRUE(refused.ok());
  const std::string why = refused.value().ReadAll();
  EXPECT_NE(refused.value().Wait(), 0) << why;
  EXPECT_NE(why.find("set policy { shared: true }"), std::string::npos) << why;
}

TEST(LearnerProcessTest, ACurriculumStageOfAnotherShapeIsRefusedBeforeAnythingStarts) {
  testing::TempDir dir;
  const std::string exp = WriteLearnerExperiment(dir);
  std::ofstream(exp, std::ios::app) << "curriculum { scenario_file: \"" << FLOTILLA_SOURCE_DIR
                                    << "/deploy/configs/paper_3usv_open.textproto\" "
                                       "max_updates: 10 }\n";
  auto p = Subprocess::Spawn({"/bin/sh", "-c",
                              testing::FlotillaBinary() + " train --config '" + exp +
                                  "' --max-updates 10 --run-dir '" + dir.path() + "/run' 2>&1"},
                             true);
  ASSERT_TRUE(p.ok());
  const std::string out = p.value().ReadAll();
  EXPECT_EQ(p.value().Wait(), 2) << out;
  EXPECT_NE(out.find("curriculum[0].scenario_file: "), std::string::npos) << out;
  EXPECT_NE(out.find("gives 3 agents x 32 observations, scenario_file 2 x 13"), std::string::npos)
      << out;
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/run/policy.pb"));
}

// kill -9 between checkpoints: the resumed learner has, from its checkpoint and journal, every
// transition it had acknowledged, and the actor writes the rest again; the final ledger has
// the actor's stream without a gap.
TEST(LearnerProcessTest, ALearnerKilledBetweenCheckpointsResumesWithEverythingItAcknowledged) {
  testing::TempDir dir;
  const std::string exp = WriteLearnerExperiment(dir, "checkpoint_every: 1000000");
  const std::string run = testing::UniqueRun("journal");
  const std::string domain = std::to_string(testing::TestDomain());
  const std::vector<std::string> learner_args = {
      "--config", exp, "--run", run, "--run-dir", dir.path() + "/run", "--domain", domain};
  const std::string first_log = dir.path() + "/learner-1.log";
  auto first = SpawnLearnerLoggedTo(learner_args, first_log);
  ASSERT_TRUE(first.ok()) << first.status().message();
  testing::JsonProcess actor(StartActor1(exp, run, domain));
  ASSERT_TRUE(actor.WaitFor(
      [](const nlohmann::json& s) { return testing::U(s, "transitions_acked") >= 4000; },
      std::chrono::seconds(60)))
      << actor.last().dump() << "\n"
      << Tail(first_log);
  const uint64_t acked_before_kill = testing::U(actor.last(), "transitions_acked");
  first.value().Signal(SIGKILL);
  EXPECT_EQ(first.value().Wait(), 128 + SIGKILL);
  std::vector<std::string> resume = learner_args;
  resume.push_back("--resume");
  const std::string second_log = dir.path() + "/learner-2.log";
  auto second = SpawnLearnerLoggedTo(resume, second_log);
  ASSERT_TRUE(second.ok()) << second.status().message();
  // The actor follows the new incarnation, writes what it had not had acknowledged again,
  // and goes on.
  ASSERT_TRUE(actor.WaitFor(
      [&](const nlohmann::json& s) {
        return testing::U(s, "transitions_resent") > 0 &&
               testing::U(s, "transitions_acked") >= acked_before_kill + 4000;
      },
      std::chrono::seconds(60)))
      << actor.last().dump() << "\n"
      << Tail(second_log);
  second.value().Signal(SIGTERM);
  EXPECT_EQ(second.value().Wait(), 0) << Tail(second_log);
  const uint64_t acked = testing::U(actor.last(), "transitions_acked");
  actor.Signal(SIGTERM);
  EXPECT_EQ(actor.Finish(), 0);
  const std::string manifest = ReadFile(dir.path() + "/run/checkpoint/manifest.textproto");
  const size_t life = manifest.find("ingest {");
  ASSERT_NE(life, std::string::npos) << manifest;
  const std::string entry = manifest.substr(life, manifest.find('}', life) - life);
  auto field = [&entry](const std::string& name) -> uint64_t {
    const size_t at = entry.find(name + ": ");
    return at == std::string::npos ? 0 : std::stoull(entry.substr(at + name.size() + 2));
  };
  EXPECT_EQ(field("gaps"), 0u) << entry;
  EXPECT_EQ(entry.find("missing:"), std::string::npos) << entry;
  EXPECT_GE(field("transitions"), acked) << entry;
}

}  // namespace
}  // namespace flotilla
