// Long: a real training run with flotilla train (label `long`).
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "common/subprocess.h"
#include "policy/random_policy.h"
#include "tests/support/dds_test_support.h"
#include "tests/support/json_support.h"

namespace flotilla {
namespace {

struct LearnerKind {
  const char* name;
  const char* experiment;  // in deploy/configs/
  int max_updates;
};

class TrainingTest : public ::testing::TestWithParam<LearnerKind> {};

// Long: trains the paper's 2-USV setting with each learner kind (MADDPG, independent DDPG,
// REINFORCE) through the real processes and checks that the learned policy does what a
// random one cannot (random: success 0.00).
TEST_P(TrainingTest, Paper2UsvLiftsSuccessFarAboveRandom) {
  const LearnerKind& kind = GetParam();
  testing::TempDir dir;
  const std::string flotilla = testing::FlotillaBinary();
  const std::string run_dir = dir.path() + "/run";
  const int rc = std::system((flotilla + " train --config " FLOTILLA_SOURCE_DIR "/deploy/configs/" +
                              kind.experiment + " --actors 2 --max-updates " +
                              std::to_string(kind.max_updates) + " --run-dir " + run_dir + " > " +
                              dir.path() + "/train.log 2>&1")
                                 .c_str());
  ASSERT_EQ(rc, 0) << "flotilla train failed; see its log";
  auto eval =
      Subprocess::Spawn({flotilla, "eval", "--policy", run_dir + "/policy.pb", "--config",
                         std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/paper_2usv.textproto",
                         "--episodes", "200", "--seed", "7", "--json"},
                        true);
  ASSERT_TRUE(eval.ok());
  const std::string out = eval.value().ReadAll();
  EXPECT_EQ(eval.value().Wait(), 0);
  EXPECT_GE(testing::JsonField(out, "success_rate"), 0.5) << out;
}

INSTANTIATE_TEST_SUITE_P(
    LearnerKinds, TrainingTest,
    ::testing::Values(LearnerKind{"maddpg", "experiment_paper_2usv.textproto", 45000},
                      LearnerKind{"ddpg", "experiment_paper_2usv_ddpg.textproto", 45000},
                      LearnerKind{"reinforce", "experiment_paper_2usv_reinforce.textproto", 1500}),
    [](const ::testing::TestParamInfo<LearnerKind>& info) { return info.param.name; });

}  // namespace
}  // namespace flotilla
