#include "common/experiment.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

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

TEST(ExperimentTest, AMinimalFileGetsThePapersDefaults) {
  testing::TempDir dir;
  Result<ExperimentConfig> e = LoadExperiment(Write(dir, ""));
  ASSERT_TRUE(e.ok()) << e.status().message();
  const LearnerSettings& l = e.value().learner;
  EXPECT_EQ(l.batch_size, 1024);
  EXPECT_DOUBLE_EQ(l.gamma, 0.95);
  EXPECT_DOUBLE_EQ(l.tau, 0.01);
  EXPECT_DOUBLE_EQ(l.action_l2, 1e-3);
  EXPECT_EQ(l.critic_hidden, (std::vector<int64_t>{64, 52, 30}));
  EXPECT_EQ(l.checkpoint_every, 10000);
  EXPECT_TRUE(l.checkpoint_replay);
  EXPECT_EQ(e.value().hidden, (std::vector<uint32_t>{64, 64}));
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
  }
  EXPECT_GE(found, 4);
}

}  // namespace
}  // namespace flotilla
