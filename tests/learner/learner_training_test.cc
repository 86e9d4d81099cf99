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

// Long: trains the paper's 2-USV setting for a few minutes on this box and checks that the
// learned policy does what a random one cannot (random: success 0.00).
TEST(LearnerProcessTest, TrainingPaper2UsvLiftsSuccessFarAboveRandom) {
  testing::TempDir dir;
  const std::string flotilla = testing::FlotillaBinary();
  const std::string run_dir = dir.path() + "/run";
  const int rc = std::system((flotilla +
                              " train --config " FLOTILLA_SOURCE_DIR
                              "/deploy/configs/experiment_paper_2usv.textproto --actors 2 "
                              "--max-updates 45000 --run-dir " +
                              run_dir + " > " + dir.path() + "/train.log 2>&1")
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

}  // namespace
}  // namespace flotilla
