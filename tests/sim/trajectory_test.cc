#include "sim/trajectory.h"

#include <gtest/gtest.h>

#include "sim/apf_controller.h"
#include "tests/sim/test_worlds.h"

namespace flotilla::sim {
namespace {

TEST(TrajectoryTest, RecordsTheResetStateAndEveryStepOfOneEpisode) {
  const ScenarioConfig cfg = testing::LoadDeployConfig("paper_2usv.textproto");
  ApfController apf;
  const Trajectory t = RecordEpisode(cfg, apf, 1);
  ASSERT_GE(t.frames.size(), 2u);
  EXPECT_LE(t.frames.size(), static_cast<size_t>(cfg.max_steps) + 1);
  EXPECT_EQ(t.frames.front().step, 0);
  EXPECT_EQ(t.frames.back().step, static_cast<int>(t.frames.size()) - 1);
  EXPECT_TRUE(t.success);  // APF solves paper_2usv's first episode of seed 1
}

TEST(TrajectoryTest, AddMarksTheStepsWithContacts) {
  ScenarioConfig cfg = testing::LoadDeployConfig("paper_2usv.textproto");
  Env env(cfg, 1, 0);
  std::vector<float> obs(2 * env.obs_dim()), rewards(2);
  env.ResetTo({{0.0f, 0.0f}, {2 * cfg.usv_size * 0.5f, 0.0f}}, {}, obs.data());
  Trajectory t;
  t.Add(env);
  const float actions[4] = {0, 0, 0, 0};
  env.Step(actions, obs.data(), rewards.data());
  t.Add(env);
  ASSERT_EQ(t.frames.size(), 2u);
  ASSERT_GT(env.last_info().usv_collisions, 0);
  EXPECT_EQ(t.usv_collision_steps, std::vector<int>{1});
  EXPECT_TRUE(t.obstacle_collision_steps.empty());
}

}  // namespace
}  // namespace flotilla::sim
