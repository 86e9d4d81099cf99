#include "sim/apf_controller.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/evaluate.h"
#include "tests/sim/test_worlds.h"

namespace flotilla::sim {
namespace {

TEST(ApfControllerTest, SolvesTheTwoUsvScenarioWhereRandomActionsFail) {
  const ScenarioConfig cfg = testing::LoadDeployConfig("paper_2usv.textproto");
  ApfController apf;
  const EvalSummary s = Evaluate(cfg, apf, 300, /*seed=*/11);
  EXPECT_GE(s.success_rate, 0.95);
  EXPECT_LE(s.usv_collision_rate, 0.05);
  EXPECT_EQ(s.disconnect_rate, 0.0);
  RandomController random(11);
  const EvalSummary r = Evaluate(cfg, random, 300, 11);
  EXPECT_LE(r.success_rate, 0.05);
  EXPECT_GT(s.mean_return, r.mean_return);
}

TEST(ApfControllerTest, MostlySolvesTheObstacleScenarios) {
  for (const char* name : {"paper_3usv.textproto", "paper_4usv.textproto"}) {
    const ScenarioConfig cfg = testing::LoadDeployConfig(name);
    ApfController apf;
    const EvalSummary s = Evaluate(cfg, apf, 200, /*seed=*/12);
    EXPECT_GE(s.success_rate, 0.8) << name;
    EXPECT_LE(s.obstacle_collision_rate, 0.3) << name;
    // The return's components account for all of it, and the penalties are felt.
    double sum = 0;
    for (double c : s.component_return) sum += c;
    EXPECT_NEAR(sum, s.mean_return, 1e-3 * std::abs(s.mean_return)) << name;
    EXPECT_LT(s.component_return[kCollision], 0.0) << name;
    EXPECT_GT(s.component_return[kDistance], 0.0) << name;
  }
}

TEST(ApfControllerTest, ActionsStayInRange) {
  const ScenarioConfig cfg = testing::LoadDeployConfig("paper_4usv.textproto");
  Env env(cfg, 3, 0);
  std::vector<float> obs(cfg.num_usvs * env.obs_dim()), act(cfg.num_usvs * 2), rew(cfg.num_usvs);
  ApfController apf;
  env.Reset(obs.data());
  for (int s = 0; s < 200; ++s) {
    apf.Act(env, obs.data(), act.data());
    for (float a : act) {
      EXPECT_LE(std::fabs(a), 1.0f);
      EXPECT_TRUE(std::isfinite(a));
    }
    if (env.Step(act.data(), obs.data(), rew.data()).done()) env.Reset(obs.data());
  }
}

}  // namespace
}  // namespace flotilla::sim
