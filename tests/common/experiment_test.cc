#include "common/experiment.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "idl/experiment.pb.h"
#include "tests/support/dds_test_support.h"

namespace flotilla {
namespace {

// Writes an experiment naming the repository's paper_2usv scenario, plus `extra`.
std::string Write(const testing::TempDir& dir, const std::string& extra) {
  const std::string path = dir.path() + "/experiment.textproto";
  std::ofstream(path) << "name: \"t\"\nscenario_file: \"" << FLOTILLA_SOURCE_DIR
                      << "/deploy/configs/paper_2usv.textproto\"\n"
                      << extra;
  return path;
}

// The settings' defaults are the schema's: every field of DefaultExperiment() equals the
// default the .proto declares (read from the generated code, not restated here).
TEST(ExperimentTest, DefaultSettingsAreTheSchemasDefaults) {
  const ExperimentConfig d = DefaultExperiment();
  const proto::ActorConfig a;
  const proto::ExplorationConfig x;
  const proto::LearnerConfig l;
  const proto::TrainerProto t;
  EXPECT_EQ(d.domain, proto::DdsConfig().domain());
  EXPECT_EQ(d.actor.envs, static_cast<int>(a.envs()));
  EXPECT_EQ(d.actor.seed, a.seed());
  EXPECT_EQ(d.actor.exploration.warmup_steps, x.warmup_steps());
  EXPECT_EQ(d.actor.exploration.sigma_start, x.sigma_start());
  EXPECT_EQ(d.actor.exploration.sigma_end, x.sigma_end());
  EXPECT_EQ(d.actor.exploration.sigma_decay_steps, x.sigma_decay_steps());
  EXPECT_EQ(d.actor.batch_bytes, a.batch_bytes());
  EXPECT_EQ(d.actor.memory_cap_mb, a.memory_cap_mb());
  EXPECT_EQ(d.actor.status_period_s, a.status_period_s());
  EXPECT_EQ(d.actor.write_timeout_ms, a.write_timeout_ms());
  EXPECT_EQ(d.actor.max_env_steps_per_s, a.max_env_steps_per_s());
  EXPECT_EQ(d.learner.replay_capacity, static_cast<int64_t>(l.replay_capacity()));
  EXPECT_EQ(d.learner.limiter.samples_per_insert, l.samples_per_insert());
  EXPECT_EQ(d.learner.limiter.min_size_to_sample, static_cast<int64_t>(l.min_size_to_sample()));
  EXPECT_EQ(d.learner.limiter.error_buffer, l.error_buffer());
  EXPECT_EQ(d.learner.trainer.centralised, t.centralised());
  EXPECT_EQ(d.learner.trainer.gamma, t.gamma());
  EXPECT_EQ(d.learner.trainer.tau, t.tau());
  EXPECT_EQ(d.learner.trainer.actor_lr, t.actor_lr());
  EXPECT_EQ(d.learner.trainer.critic_lr, t.critic_lr());
  EXPECT_EQ(d.learner.trainer.grad_clip, t.grad_clip());
  EXPECT_EQ(d.learner.trainer.action_l2, t.action_l2());
  EXPECT_EQ(d.learner.trainer.preactivation_l2, t.preactivation_l2());
  EXPECT_EQ(d.learner.trainer.batch_size, static_cast<int>(t.batch_size()));
  EXPECT_EQ(d.learner.trainer.threads, static_cast<int>(l.threads()));
  EXPECT_EQ(d.learner.trainer.seed, l.seed());
  EXPECT_EQ(d.learner.publish_every, static_cast<int>(l.publish_every()));
  EXPECT_EQ(d.learner.eval_every, static_cast<int>(l.eval_every()));
  EXPECT_EQ(d.learner.eval_episodes, static_cast<int>(l.eval_episodes()));
  EXPECT_EQ(d.learner.eval_seed, l.eval_seed());
  EXPECT_EQ(d.learner.metrics_period_s, l.metrics_period_s());
  EXPECT_EQ(d.learner.seed, l.seed());
  EXPECT_EQ(d.learner.checkpoint_every, static_cast<int64_t>(l.checkpoint_every()));
  EXPECT_EQ(d.learner.checkpoint_replay, l.checkpoint_replay());
  EXPECT_EQ(d.learner.replicas, static_cast<int>(l.replicas()));
  // Repeated fields have no schema default; their comments name it.
  EXPECT_EQ(d.actor.policy_hidden, (std::vector<uint32_t>{64, 64}));
  EXPECT_EQ(d.learner.trainer.actor_hidden, (std::vector<int64_t>{64, 64}));
  EXPECT_EQ(d.learner.trainer.critic_hidden, (std::vector<int64_t>{64, 52, 30}));
}

TEST(ExperimentTest, AMinimalFileGetsThePapersDefaults) {
  testing::TempDir dir;
  Result<ExperimentConfig> e = LoadExperiment(Write(dir, ""));
  ASSERT_TRUE(e.ok()) << e.status().message();
  const LearnerSettings& l = e.value().learner;
  EXPECT_EQ(l.trainer.batch_size, 1024);
  EXPECT_DOUBLE_EQ(l.trainer.gamma, 0.95);
  EXPECT_DOUBLE_EQ(l.trainer.tau, 0.01);
  EXPECT_DOUBLE_EQ(l.trainer.action_l2, 1e-3);
  EXPECT_EQ(l.trainer.critic_hidden, (std::vector<int64_t>{64, 52, 30}));
  EXPECT_EQ(l.checkpoint_every, 10000);
  EXPECT_TRUE(l.checkpoint_replay);
  EXPECT_EQ(e.value().actor.policy_hidden, (std::vector<uint32_t>{64, 64}));
  EXPECT_NE(e.value().text.find("scenario_file"), std::string::npos);
}

TEST(ExperimentTest, ABadFieldIsNamedWithItsLine) {
  testing::TempDir dir;
  const struct {
    const char* text;
    const char* field;
  } cases[] = {
      {"learner {\n  trainer { gamma: 1.5 }\n}\n", ":4: learner.trainer.gamma"},
      {"learner {\n  trainer { action_l2: -1 }\n}\n", ":4: learner.trainer.action_l2"},
      {"learner {\n  threads: 0\n}\n", ":4: learner.threads"},
      {"actor {\n  envs: 0\n}\n", ":4: actor.envs"},
      {"policy {\n  hidden: 0\n}\n", ":4: policy.hidden[0]"},
      {"curriculum {\n  scenario_file: \"a\"\n}\n", ":3: curriculum[0].max_updates"},
      {"curriculum {\n  scenario_file: \"a\" promote_success: 1.5\n}\n",
       ":4: curriculum[0].promote_success"},
      {"learner { trainer { algorithm: REINFORCE } }\n", "actor.exploration.warmup_steps"},
      {"actor {\n  exploration { warmup_steps: 0 sigma_start: 0.3 sigma_end: 0.1 }\n}\n"
       "learner { trainer { algorithm: REINFORCE } }\n",
       ":4: actor.exploration.sigma_end"},
      {"actor { exploration { warmup_steps: 0 sigma_start: 0.1 sigma_end: 0.1 } }\n"
       "policy {\n  shared: true\n}\nlearner { trainer { algorithm: REINFORCE } }\n",
       ":5: policy.shared"},
      {"learner {\n  trainer { twin_critics: true }\n}\n", ":4: learner.trainer.twin_critics"},
      {"policy { shared: true }\nlearner {\n  trainer { policy_delay: 0 }\n}\n",
       ":5: learner.trainer.policy_delay"},
      {"policy { shared: true }\nlearner {\n  trainer { target_noise: -1 }\n}\n",
       ":5: learner.trainer.target_noise"},
      {"policy {\n  attention: 16\n}\n", ":4: policy.attention"},
      {"learner {\n  trainer { preactivation_l2: 0.001 }\n}\n",
       ":4: learner.trainer.preactivation_l2: needs policy.shared"},
      {"learner {\n  trainer { average_tau: 0.001 }\n}\n",
       ":4: learner.trainer.average_tau: needs policy.shared"},
      {"policy { shared: true }\nlearner {\n  trainer { average_tau: 1.5 }\n}\n",
       ":5: learner.trainer.average_tau: must be in [0, 1]"},
      {"learner {\n  replicas: 0\n}\n", ":4: learner.replicas: must be in 1..64"},
      {"learner {\n  replicas: 3\n}\n", ":4: learner.replicas: must divide"},
      {"actor { exploration { warmup_steps: 0 sigma_start: 0.1 sigma_end: 0.1 } }\n"
       "learner {\n  replicas: 2 trainer { algorithm: REINFORCE } }\n",
       ":5: learner.replicas: must be 1 for REINFORCE"},
  };
  for (const auto& c : cases) {
    Result<ExperimentConfig> e = LoadExperiment(Write(dir, c.text));
    ASSERT_FALSE(e.ok()) << c.text;
    EXPECT_NE(e.status().message().find(c.field), std::string::npos) << e.status().message();
  }
  Result<ExperimentConfig> unknown = LoadExperiment(Write(dir, "learner { no_such: 1 }\n"));
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("no_such"), std::string::npos);
  EXPECT_FALSE(LoadExperiment(dir.path() + "/missing.textproto").ok());
}

TEST(ExperimentTest, EveryShippedExperimentLoadsAndNamesAnExistingScenario) {
  int found = 0;
  const std::string dir = std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs";
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("experiment_", 0) != 0) continue;
    ++found;
    Result<ExperimentConfig> e = LoadExperiment(entry.path().string());
    ASSERT_TRUE(e.ok()) << e.status().message();
    EXPECT_TRUE(std::filesystem::exists(e.value().scenario_path)) << name;
    for (const CurriculumStage& stage : e.value().curriculum) {
      EXPECT_TRUE(std::filesystem::exists(stage.scenario_path)) << name;
    }
  }
  EXPECT_GE(found, 4);
}

// A derived experiment is its base with its own fields: what runs and what a checkpoint
// compares (`text`) is the merged configuration, and a bad field is named in the file that
// writes it.
TEST(ExperimentTest, ADerivedExperimentIsTheMergedConfiguration) {
  testing::TempDir dir;
  const std::string base = Write(dir, "learner {\n  trainer { batch_size: 64 }\n}\n");
  std::filesystem::rename(base, dir.path() + "/base.textproto");
  const std::string child = dir.path() + "/child.textproto";
  std::ofstream(child) << "base_file: \"base.textproto\"\nname: \"c\"\n"
                       << "learner { trainer { gamma: 0.9 } }\n";
  Result<ExperimentConfig> e = LoadExperiment(child);
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_EQ(e.value().name, "c");
  EXPECT_EQ(e.value().learner.trainer.batch_size, 64);
  EXPECT_DOUBLE_EQ(e.value().learner.trainer.gamma, 0.9);
  EXPECT_NE(e.value().text.find("batch_size: 64"), std::string::npos) << e.value().text;
  EXPECT_EQ(e.value().text.find("base_file"), std::string::npos) << e.value().text;
  // The base's scenario_file (absolute here) is the scenario of the derived experiment.
  EXPECT_EQ(e.value().scenario_path,
            std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/paper_2usv.textproto");
  std::ofstream(dir.path() + "/base.textproto", std::ios::app) << "actor {\n  envs: 0\n}\n";
  Result<ExperimentConfig> bad = LoadExperiment(child);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find(dir.path() + "/base.textproto:7: actor.envs"),
            std::string::npos)
      << bad.status().message();
}

}  // namespace
}  // namespace flotilla
