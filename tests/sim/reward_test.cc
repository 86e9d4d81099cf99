#include "sim/reward.h"

#include <gtest/gtest.h>

#include "tests/sim/test_worlds.h"

namespace flotilla::sim {
namespace {

// A world with USVs at `pos`, each matched to target i, graph built.
WorldState World(const ScenarioConfig& cfg, std::vector<Vec2> pos) {
  WorldState w;
  w.pos = pos;
  w.vel.assign(pos.size(), Vec2{});
  w.targets = cfg.targets;
  w.assigned.resize(pos.size());
  for (size_t i = 0; i < pos.size(); ++i) w.assigned[i] = static_cast<int>(i);
  for (const Circle& c : cfg.static_obstacles)
    w.obstacles.push_back({c.center, c.radius, {}, false});
  w.graph.Build(w.pos.data(), static_cast<int>(pos.size()), cfg.rho_c);
  return w;
}

struct Computed {
  StepInfo info;
  float rewards[kMaxUsvs] = {};
};

Computed Compute(const ScenarioConfig& cfg, const WorldState& w) {
  Computed c;
  ComputeRewards(cfg, w, &c.info, c.rewards);
  return c;
}

ScenarioConfig TwoUsvs() {
  ScenarioConfig cfg = testing::SimpleScenario(2);
  cfg.targets = {{-0.5f, 0.5f}, {0.5f, 0.5f}};
  return cfg;
}

TEST(RewardTest, DistanceRewardIsKOverDAndBoundedNearZero) {
  ScenarioConfig cfg = TwoUsvs();
  // USV 0 is 0.5 from its target; USV 1 is 0.01 from its own, bounded at distance_floor 0.1.
  const Computed c = Compute(cfg, World(cfg, {{-0.5f, 0.0f}, {0.49f, 0.5f}}));
  EXPECT_NEAR(c.info.components[0][kDistance], 0.1f / 0.5f, 1e-6f);
  EXPECT_NEAR(c.info.components[1][kDistance], 0.1f / 0.1f, 1e-6f);
}

TEST(RewardTest, UsvCollisionPenalisesBothOnce) {
  ScenarioConfig cfg = TwoUsvs();
  const Computed c = Compute(cfg, World(cfg, {{0.0f, 0.0f}, {0.05f, 0.0f}}));  // < 2*0.04
  EXPECT_EQ(c.info.usv_collisions, 1);
  EXPECT_EQ(c.info.threat_intrusions, 0);
  EXPECT_FLOAT_EQ(c.info.components[0][kCollision], -1.0f);
  EXPECT_FLOAT_EQ(c.info.components[1][kCollision], -1.0f);
  EXPECT_FLOAT_EQ(c.info.components[0][kThreat], 0.0f);
}

TEST(RewardTest, CriticalAreaPenaltyGrowsLinearlyInsideTwoSizesPlusSigma) {
  ScenarioConfig cfg = TwoUsvs();
  // Contact at 0.08, critical edge at 0.18: at 0.13 the fraction is 0.5, weight 0.5.
  const Computed c = Compute(cfg, World(cfg, {{0.0f, 0.0f}, {0.13f, 0.0f}}));
  EXPECT_EQ(c.info.usv_collisions, 0);
  EXPECT_EQ(c.info.threat_intrusions, 1);
  EXPECT_NEAR(c.info.components[0][kThreat], -0.25f, 1e-5f);
  EXPECT_NEAR(c.info.components[1][kThreat], -0.25f, 1e-5f);
  const Computed outside = Compute(cfg, World(cfg, {{0.0f, 0.0f}, {0.19f, 0.0f}}));
  EXPECT_EQ(outside.info.threat_intrusions, 0);
  EXPECT_FLOAT_EQ(outside.info.components[0][kThreat], 0.0f);
}

TEST(RewardTest, ObstacleCollisionAndCriticalAreaCount) {
  ScenarioConfig cfg = TwoUsvs();
  cfg.static_obstacles = {{{0.0f, 0.0f}, 0.25f}};
  // USV 0 inside the obstacle (0.2 < 0.29); USV 1 at 0.34: critical (0.29 + 0.1 = 0.39),
  // fraction (0.39 - 0.34) / 0.1 = 0.5.
  const Computed c = Compute(cfg, World(cfg, {{0.2f, 0.0f}, {0.0f, 0.34f}}));
  EXPECT_EQ(c.info.obstacle_collisions, 1);
  EXPECT_FLOAT_EQ(c.info.components[0][kCollision], -1.0f);
  EXPECT_FLOAT_EQ(c.info.components[1][kCollision], 0.0f);
  EXPECT_NEAR(c.info.components[1][kThreat], -0.25f, 1e-5f);
}

TEST(RewardTest, ObstacleThreatCanBeWaivedInsideOnesOwnTargetOnly) {
  ScenarioConfig cfg = TwoUsvs();
  cfg.static_obstacles = {{{0.0f, 0.0f}, 0.25f}};
  cfg.targets = {{0.0f, 0.34f}, {0.34f, 0.0f}};
  // Both USVs 0.34 from the obstacle (fraction 0.5); USV 0 sits on its target, USV 1 is
  // 0.48 m from its own, outside it (target_size 0.25).
  const WorldState w = World(cfg, {{0.0f, 0.34f}, {0.0f, -0.34f}});
  const Computed paid = Compute(cfg, w);
  EXPECT_NEAR(paid.info.components[0][kThreat], -0.25f, 1e-5f);
  EXPECT_NEAR(paid.info.components[1][kThreat], -0.25f, 1e-5f);
  cfg.reward.obstacle_threat_in_target = false;
  const Computed waived = Compute(cfg, w);
  EXPECT_FLOAT_EQ(waived.info.components[0][kThreat], 0.0f);
  EXPECT_NEAR(waived.info.components[1][kThreat], -0.25f, 1e-5f);
  // Still counted as an intrusion, and touching the obstacle still costs the collision.
  EXPECT_EQ(waived.info.obstacle_threat_intrusions, 2);
  const Computed touching = Compute(cfg, World(cfg, {{0.0f, 0.2f}, {0.0f, -0.34f}}));
  EXPECT_FLOAT_EQ(touching.info.components[0][kCollision], -1.0f);
}

TEST(RewardTest, LeavingTheArenaOrTheFleetCostsTheLeavePenalty) {
  ScenarioConfig cfg = testing::SimpleScenario(3);
  cfg.targets = {{-0.5f, 0.5f}, {0.0f, 0.5f}, {0.5f, 0.5f}};
  // USV 0 outside the arena; USV 2 alone, 1.5 from the others.
  const Computed c = Compute(cfg, World(cfg, {{-1.05f, 0.0f}, {-0.9f, 0.0f}, {0.7f, 0.0f}}));
  EXPECT_EQ(c.info.out_of_arena, 1);
  EXPECT_FLOAT_EQ(c.info.components[0][kLeave], -5.0f);
  EXPECT_FLOAT_EQ(c.info.components[1][kLeave], 0.0f);
  EXPECT_FLOAT_EQ(c.info.components[2][kLeave], -5.0f);
}

TEST(RewardTest, SharedRewardGivesEveryUsvTheTeamSum) {
  ScenarioConfig cfg = TwoUsvs();
  const WorldState w = World(cfg, {{-0.5f, 0.0f}, {0.25f, 0.5f}});
  const Computed own = Compute(cfg, w);
  cfg.reward.shared = true;
  const Computed team = Compute(cfg, w);
  EXPECT_FLOAT_EQ(team.rewards[0], own.rewards[0] + own.rewards[1]);
  EXPECT_FLOAT_EQ(team.rewards[1], own.rewards[0] + own.rewards[1]);
}

TEST(RewardTest, MpeRewardMixesGlobalCoverageAndLocalContacts) {
  ScenarioConfig cfg = testing::LoadDeployConfig("mpe_simple_spread.textproto");
  cfg.num_usvs = 2;
  cfg.targets = {{0.0f, 0.0f}, {1.0f, 0.0f}};
  WorldState w;
  w.pos = {{0.0f, 0.3f}, {0.0f, 0.1f}};  // 0.2 apart: in contact (sizes 0.15 + 0.15)
  w.vel.assign(2, Vec2{});
  w.targets = cfg.targets;
  w.assigned = {0, 1};
  w.graph.Build(w.pos.data(), 2, cfg.rho_c);
  const Computed c = Compute(cfg, w);
  // global = -(0.1 + sqrt(1 + 0.01)); reward = 0.5 * global + 0.5 * (-1).
  const float global = -(0.1f + std::sqrt(1.01f));
  EXPECT_NEAR(c.rewards[0], 0.5f * global - 0.5f, 1e-5f);
  EXPECT_NEAR(c.rewards[1], 0.5f * global - 0.5f, 1e-5f);
  EXPECT_EQ(c.info.usv_collisions, 1);
}

}  // namespace
}  // namespace flotilla::sim
