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

// What a kind's recipe reaches from every seed on 200 episodes of paper_2usv. A random policy
// scores success 0.00 and return -37.7 there, APF 1.00 and 34.3.
struct LearnerKind {
  const char* name;
  const char* experiment;  // in deploy/configs/
  int max_updates;
  double min_success;
  double min_return;
};

class TrainingTest : public ::testing::TestWithParam<LearnerKind> {};

// Long: trains the paper's 2-USV setting with each learner kind (MADDPG, independent DDPG,
// REINFORCE) through the real processes and checks that the learned policy does what a
// random one cannot.
TEST_P(TrainingTest, Paper2UsvLearnsFarAboveRandom) {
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
  EXPECT_GE(testing::JsonField(out, "success_rate"), kind.min_success) << out;
  EXPECT_GE(testing::JsonField(out, "mean_return"), kind.min_return) << out;
}

INSTANTIATE_TEST_SUITE_P(
    LearnerKinds, TrainingTest,
    ::testing::Values(LearnerKind{"maddpg", "experiment_paper_2usv.textproto", 45000, 0.5, 0.0},
                      // Independent DDPG's recipe leaves both USVs at one target in about one run
                      // of three (success 0.000, return 15-28; docs/results/paper.md), so it is
                      // held to its return, which a learner that does not learn stays far below.
                      LearnerKind{"ddpg", "experiment_paper_2usv_ddpg.textproto", 45000, 0.0, 0.0},
                      LearnerKind{"reinforce", "experiment_paper_2usv_reinforce.textproto", 1500,
                                  0.5, 0.0}),
    [](const ::testing::TestParamInfo<LearnerKind>& info) { return info.param.name; });

}  // namespace
}  // namespace flotilla
