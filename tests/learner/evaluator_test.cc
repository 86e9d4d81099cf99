#include "learner/evaluator.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "policy/random_policy.h"
#include "sim/env_spec.h"
#include "tests/support/shipped_scenario.h"

namespace flotilla::learner {
namespace {

sim::ScenarioConfig Scenario() { return testing::ShippedScenario("paper_2usv"); }

TEST(EvaluatorTest, EvaluatesInTheBackgroundOnTheSameEpisodesAsInTheForeground) {
  const sim::ScenarioConfig cfg = Scenario();
  Evaluator evaluator(cfg, /*episodes=*/20, /*seed=*/5);
  const PolicyParams p = policy::RandomPolicy({sim::MakeEnvSpec(cfg), {16}}, 3);
  EXPECT_FALSE(evaluator.TakeResult().has_value());
  evaluator.Request(p, /*version=*/40);
  evaluator.WaitIdle();
  std::optional<EvalResult> got = evaluator.TakeResult();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->version, 40u);
  EXPECT_EQ(got->summary.episodes, 20);
  const EvalResult now = evaluator.EvaluateNow(p, 40);
  EXPECT_EQ(got->summary.mean_return, now.summary.mean_return);
  EXPECT_EQ(got->summary.success_rate, now.summary.success_rate);
  EXPECT_FALSE(evaluator.TakeResult().has_value()) << "a result is handed over once";
}

TEST(EvaluatorTest, ANewerRequestReplacesOneNotYetStarted) {
  const sim::ScenarioConfig cfg = Scenario();
  Evaluator evaluator(cfg, /*episodes=*/5, /*seed=*/5);
  const PolicyParams p = policy::RandomPolicy({sim::MakeEnvSpec(cfg), {8}}, 3);
  for (uint64_t v = 1; v <= 50; ++v) evaluator.Request(p, v);
  evaluator.WaitIdle();
  std::optional<EvalResult> got = evaluator.TakeResult();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->version, 50u) << "the newest version is the one judged last";
}

}  // namespace
}  // namespace flotilla::learner
