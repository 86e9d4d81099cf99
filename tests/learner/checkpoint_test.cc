#include "learner/checkpoint.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <vector>

#include "common/experiment.h"
#include "common/rng.h"
#include "idl/experiment.pb.h"
#include "idl/options.pb.h"
#include "idl/scenario.pb.h"
#include "learner/maddpg_trainer.h"
#include "learner/rate_limiter.h"
#include "learner/replay_table.h"
#include "tests/support/dds_test_support.h"

namespace flotilla::learner {
namespace {

const EnvSpec kShape{2, 5, 2};

TrainerSettings SmallTrainer(uint64_t seed = 7) {
  TrainerSettings t = DefaultExperiment().learner.trainer;
  t.seed = seed;
  t.batch_size = 32;
  t.actor_hidden = {16};
  t.critic_hidden = {16, 8};
  return t;
}

// An experiment and scenario as the loaders would give them; only the parts a
// checkpoint keeps matter here.
ExperimentConfig Experiment(const std::string& learner_text) {
  ExperimentConfig e;
  e.text = "name: \"t\"\nscenario_file: \"s.textproto\"\nlearner { " + learner_text + " }\n";
  e.learner.replay_capacity = 400;
  e.learner.seed = 7;
  return e;
}

sim::ScenarioConfig Scenario(int usvs = 2) {
  sim::ScenarioConfig s = sim::DefaultScenario();
  s.text = "name: \"s\"\nnum_usvs: " + std::to_string(usvs) + "\n";
  return s;
}

void FillRandom(ReplayTable& t, int rows, uint64_t seed) {
  Rng rng(seed, 0);
  const size_t obs = rows * 2 * 5, act = rows * 2 * 2, ag = rows * 2;
  std::vector<float> o(obs), a(act), r(ag), n(obs);
  std::vector<uint8_t> d(ag);
  for (float& x : o) x = rng.Uniform(-1, 1);
  for (float& x : n) x = rng.Uniform(-1, 1);
  for (float& x : a) x = rng.Uniform(-1, 1);
  for (float& x : r) x = rng.Uniform(-1, 0);
  for (uint8_t& x : d) x = rng.Uniform() < 0.1f;
  t.Insert({o.data(), a.data(), r.data(), n.data(), d.data(), rows, 3, 1});
}

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// The file of the current checkpoint whose name starts with `prefix`.
std::string CheckpointFile(const std::string& dir, const std::string& prefix) {
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0) return e.path().string();
  }
  return "";
}

const RateLimiterSettings kLimits{/*samples_per_insert=*/1, /*min_size_to_sample=*/1,
                                  /*error_buffer=*/1000};

struct Trained {
  Trained() : table(kShape, 400, 3), limiter(kLimits, 32), trainer(SmallTrainer(7), kShape) {
    FillRandom(table, 300, 11);
    limiter.Inserted(300);
    for (int i = 0; i < 5; ++i) {
      trainer.Update(table, 0);
      limiter.Sampled();
    }
    run.updates = 5;
    run.policy_version = 4;
    run.transitions_received = 300;
    run.training_s = 1.5;
  }
  CheckpointParts parts(bool with_replay = true) {
    return {&trainer, with_replay ? &table : nullptr, &limiter, &run};
  }
  ReplayTable table;
  RateLimiter limiter;
  MaddpgTrainer trainer;
  RunCounters run;
};

// Parts a resumed run restores into: other initial weights, an empty table, zero counts.
struct Fresh {
  Fresh() : table(kShape, 400, 0), limiter(kLimits, 32), trainer(SmallTrainer(99), kShape) {}
  CheckpointParts parts() { return {&trainer, &table, &limiter, &run}; }
  ReplayTable table;
  RateLimiter limiter;
  MaddpgTrainer trainer;
  RunCounters run;
};

// Every actor weight and bias of two policies, bit for bit.
void ExpectSameActors(const PolicyParams& a, const PolicyParams& b) {
  ASSERT_EQ(a.agents.size(), b.agents.size());
  for (size_t i = 0; i < a.agents.size(); ++i) {
    for (size_t l = 0; l < a.agents[i].size(); ++l) {
      EXPECT_EQ(a.agents[i][l].weight, b.agents[i][l].weight) << "agent " << i << " layer " << l;
      EXPECT_EQ(a.agents[i][l].bias, b.agents[i][l].bias) << "agent " << i << " layer " << l;
    }
  }
}

TEST(CheckpointTest, AResumedRunMakesTheSameNextUpdateAsAnUninterruptedOne) {
  testing::TempDir dir;
  Checkpointer ck(dir.path() + "/checkpoint", Experiment(""), Scenario());
  Trained run;
  ASSERT_TRUE(ck.Write(run.parts()).ok());
  // Uninterrupted: insert more data, then update.
  FillRandom(run.table, 50, 12);
  const UpdateStats a = run.trainer.Update(run.table, 9);

  Fresh f;
  auto restored = ck.Restore(f.parts());
  ASSERT_TRUE(restored.ok()) << restored.status().message();
  EXPECT_TRUE(restored.value()) << "the table was restored";
  EXPECT_EQ(f.trainer.updates(), 5);
  EXPECT_EQ(f.run.updates, 5);
  EXPECT_EQ(f.run.policy_version, 4u);
  EXPECT_EQ(f.run.transitions_received, 300u);
  EXPECT_DOUBLE_EQ(f.run.training_s, 1.5);
  EXPECT_EQ(f.limiter.inserted(), 300);
  EXPECT_EQ(f.limiter.sampled(), 5 * 32);
  FillRandom(f.table, 50, 12);
  const UpdateStats b = f.trainer.Update(f.table, 9);

  EXPECT_EQ(a.critic_loss, b.critic_loss);
  EXPECT_EQ(a.actor_loss, b.actor_loss);
  EXPECT_EQ(a.lag_mean, b.lag_mean);
  ExpectSameActors(run.trainer.Policy(), f.trainer.Policy());
  // And the one after: target networks and Adam moments came back too.
  EXPECT_EQ(run.trainer.Update(run.table, 10).critic_loss,
            f.trainer.Update(f.table, 10).critic_loss);
}

TEST(CheckpointTest, ANewCheckpointReplacesThePreviousOneAndRemovesItsFiles) {
  testing::TempDir dir;
  const std::string folder = dir.path() + "/checkpoint";
  Checkpointer ck(folder, Experiment(""), Scenario());
  EXPECT_FALSE(ck.Exists());
  Trained run;
  ASSERT_TRUE(ck.Write(run.parts()).ok());
  EXPECT_TRUE(ck.Exists());
  run.trainer.Update(run.table, 5);
  run.run.updates = 6;
  ASSERT_TRUE(ck.Write(run.parts(/*with_replay=*/false)).ok());  // this time without the table
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(folder)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 2) << "manifest and one trainer file";
  Fresh f;
  auto r = ck.Restore(f.parts());
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(f.trainer.updates(), 6);
  EXPECT_FALSE(r.value()) << "no table in this checkpoint";
  EXPECT_EQ(f.table.size(), 0);
  EXPECT_EQ(f.limiter.inserted(), 0) << "the limiter's counts go with the table";
}

TEST(CheckpointTest, ACorruptOrTruncatedFileIsRefusedNamingIt) {
  testing::TempDir dir;
  const std::string folder = dir.path() + "/checkpoint";
  Checkpointer ck(folder, Experiment(""), Scenario());
  Trained run;
  ASSERT_TRUE(ck.Write(run.parts()).ok());

  const std::string trainer_file = CheckpointFile(folder, "trainer-");
  std::string bytes = Read(trainer_file);
  bytes[bytes.size() / 2] ^= 0x10;
  ASSERT_TRUE(WriteFileAtomically(trainer_file, bytes).ok());
  auto corrupt = ck.Restore(Fresh().parts());
  ASSERT_FALSE(corrupt.ok());
  EXPECT_NE(corrupt.status().message().find(trainer_file), std::string::npos);
  EXPECT_NE(corrupt.status().message().find("checksum"), std::string::npos)
      << corrupt.status().message();

  ASSERT_TRUE(ck.Write(run.parts()).ok());
  const std::string replay_file = CheckpointFile(folder, "replay-");
  bytes = Read(replay_file);
  ASSERT_TRUE(WriteFileAtomically(replay_file, bytes.substr(0, bytes.size() - 100)).ok());
  auto truncated = ck.Restore(Fresh().parts());
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.status().message().find(replay_file), std::string::npos);
  EXPECT_NE(truncated.status().message().find("truncated"), std::string::npos)
      << truncated.status().message();

  ASSERT_TRUE(WriteFileAtomically(ck.manifest_path(), "format: 1\nupdates: \"many\"").ok());
  auto bad_manifest = ck.Restore(Fresh().parts());
  ASSERT_FALSE(bad_manifest.ok());
  // One line with the place of the fault (the parser reports it, instead of logging it).
  EXPECT_NE(bad_manifest.status().message().find(ck.manifest_path() + ":2:"), std::string::npos)
      << bad_manifest.status().message();

  Checkpointer empty(dir.path() + "/none", Experiment(""), Scenario());
  auto missing = empty.Restore(Fresh().parts());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no checkpoint"), std::string::npos);
}

TEST(CheckpointTest, AWarmStartTakesTheNetworksOnlyWhateverTheConfiguration) {
  testing::TempDir dir;
  const std::string folder = dir.path() + "/checkpoint";
  Trained run;
  ASSERT_TRUE(Checkpointer(folder, Experiment(""), Scenario()).Write(run.parts()).ok());
  Result<std::string> file = Checkpointer::TrainerFile(folder);
  ASSERT_TRUE(file.ok()) << file.status().message();
  MaddpgTrainer warm(SmallTrainer(/*seed=*/99), kShape);
  ASSERT_TRUE(warm.Load(file.value(), /*weights_only=*/true).ok());
  EXPECT_EQ(warm.updates(), 0);
  ExpectSameActors(run.trainer.Policy(), warm.Policy());
  TrainerSettings other = SmallTrainer(1);
  other.actor_hidden = {8};
  MaddpgTrainer mismatched(other, kShape);
  EXPECT_FALSE(mismatched.Load(file.value(), true).ok());
  EXPECT_FALSE(Checkpointer::TrainerFile(dir.path() + "/nowhere").ok());
}

TEST(CheckpointTest, AnotherConfigurationIsRefusedNamingTheFieldButOperationalChangesAreNot) {
  testing::TempDir dir;
  const std::string folder = dir.path() + "/checkpoint";
  Trained run;
  ASSERT_TRUE(Checkpointer(folder, Experiment("trainer { batch_size: 32 }"), Scenario())
                  .Write(run.parts())
                  .ok());
  auto other = Checkpointer(folder, Experiment("trainer { batch_size: 64 }"), Scenario())
                   .Restore(Fresh().parts());
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.status().message().find("learner.trainer.batch_size"), std::string::npos)
      << other.status().message();
  auto other_world = Checkpointer(folder, Experiment("trainer { batch_size: 32 }"), Scenario(3))
                         .Restore(Fresh().parts());
  ASSERT_FALSE(other_world.ok());
  EXPECT_NE(other_world.status().message().find("num_usvs"), std::string::npos)
      << other_world.status().message();
  auto more_threads =
      Checkpointer(folder, Experiment("trainer { batch_size: 32 } threads: 2 eval_every: 7"),
                   Scenario())
          .Restore(Fresh().parts());
  EXPECT_TRUE(more_threads.ok()) << more_threads.status().message();
}

// The fields a resume may change are marked in the schema; this is the list the README
// gives, so marking or unmarking one is a visible decision.
void CollectMarked(const google::protobuf::Descriptor* d, const std::string& prefix,
                   std::set<std::string>* out) {
  for (int i = 0; i < d->field_count(); ++i) {
    const google::protobuf::FieldDescriptor* f = d->field(i);
    const std::string name = prefix + f->name();
    if (f->options().GetExtension(proto::resume_may_change)) {
      out->insert(name);
    } else if (f->message_type() != nullptr) {
      CollectMarked(f->message_type(), name + ".", out);
    }
  }
}

TEST(CheckpointTest, TheSchemaMarksExactlyTheOperationalFields) {
  std::set<std::string> experiment, scenario;
  CollectMarked(proto::Experiment::descriptor(), "", &experiment);
  CollectMarked(proto::Scenario::descriptor(), "", &scenario);
  EXPECT_EQ(experiment,
            (std::set<std::string>{"name", "scenario_file", "actor", "dds", "learner.publish_every",
                                   "learner.eval_every", "learner.eval_episodes",
                                   "learner.metrics_period_s", "learner.threads",
                                   "learner.checkpoint_every", "learner.checkpoint_replay",
                                   "learner.validation_scenario_file", "learner.pace_actors"}));
  EXPECT_EQ(scenario, (std::set<std::string>{"name"}));
}

}  // namespace
}  // namespace flotilla::learner
