#include "sim/observation.h"

#include <gtest/gtest.h>

#include "sim/env.h"
#include "tests/sim/test_worlds.h"

namespace flotilla::sim {
namespace {

TEST(ObservationTest, DimensionsFollowTheDocumentedLayouts) {
  ScenarioConfig cfg = testing::SimpleScenario(3);
  cfg.static_obstacles = {{{0.0f, 0.0f}, 0.1f}};
  cfg.num_dynamic_obstacles = 2;
  cfg.observed_obstacles = 2;
  EXPECT_EQ(ObservationWriter::Dim(cfg), 6 + 2 * 2 + 6 * 2 + 5 * 2);
  cfg.observation = ScenarioConfig::Observation::kPaper;
  EXPECT_EQ(ObservationWriter::Dim(cfg), 5);
  const ScenarioConfig mpe = testing::LoadDeployConfig("mpe_simple_spread.textproto");
  EXPECT_EQ(ObservationWriter::Dim(mpe), 18);
}

TEST(ObservationTest, LocalRowHoldsRelativeEntitiesNearestFirst) {
  ScenarioConfig cfg = testing::SimpleScenario(3);
  cfg.targets = {{-0.6f, 0.5f}, {0.0f, 0.5f}, {0.6f, 0.5f}};
  cfg.target_size = 0.2f;
  cfg.static_obstacles = {{{0.5f, -0.2f}, 0.1f}, {{-0.2f, -0.1f}, 0.05f}};
  cfg.observed_obstacles = 3;  // one more slot than obstacles: it stays empty
  Env env(cfg, 1, 0);
  std::vector<float> obs(3 * env.obs_dim());
  env.ResetTo({{0.0f, 0.0f}, {0.3f, 0.0f}, {-1.0f, 0.0f}}, {}, obs.data());
  const float* row = obs.data();  // USV 0 at the origin, matched to target 1 (0, 0.5)
  int o = 0;
  EXPECT_FLOAT_EQ(row[o++], 0.0f);  // own position
  EXPECT_FLOAT_EQ(row[o++], 0.0f);
  EXPECT_FLOAT_EQ(row[o++], 0.0f);  // own velocity
  EXPECT_FLOAT_EQ(row[o++], 0.0f);
  EXPECT_EQ(env.state().assigned[0], 1);
  EXPECT_FLOAT_EQ(row[o++], 0.0f);  // matched target
  EXPECT_FLOAT_EQ(row[o++], 0.5f);
  // Other targets, equally far: the lower index first.
  EXPECT_FLOAT_EQ(row[o++], -0.6f);
  EXPECT_FLOAT_EQ(row[o++], 0.5f);
  EXPECT_FLOAT_EQ(row[o++], 0.6f);
  EXPECT_FLOAT_EQ(row[o++], 0.5f);
  // Obstacles by surface distance: #1 (0.224 - 0.05) before #0 (0.539 - 0.1).
  const float expect_obstacles[] = {-0.2f, -0.1f, 0.05f, 0, 0, 1, 0.5f, -0.2f, 0.1f,
                                    0,     0,     1,     0, 0, 0, 0,    0,     0};
  for (float e : expect_obstacles) EXPECT_FLOAT_EQ(row[o++], e) << "at " << o - 1;
  // Other USVs nearest first; the one 1.0 away is beyond rho_c 0.9 (mask 0).
  const float expect_usvs[] = {0.3f, 0, 0, 0, 1, -1.0f, 0, 0, 0, 0};
  for (float e : expect_usvs) EXPECT_FLOAT_EQ(row[o++], e) << "at " << o - 1;
  EXPECT_EQ(o, env.obs_dim());
}

// Three USVs, both obstacles observed. From a USV at the origin obstacle #0 has clearance 0.4
// (centre 0.5 away along x) and #1 clearance 0.3 (0.3 + 0.05 away along -y).
ScenarioConfig TwoObstaclesOfTwoSizes() {
  ScenarioConfig cfg = testing::SimpleScenario(3);
  cfg.targets = {{-0.6f, 0.5f}, {0.0f, 0.5f}, {0.6f, 0.5f}};
  cfg.target_size = 0.2f;
  cfg.static_obstacles = {{{0.5f, 0.0f}, 0.1f}, {{0.0f, -0.35f}, 0.05f}};
  cfg.observed_obstacles = 2;
  return cfg;
}

// obstacle_offset: RIM points at the nearest rim point: its length is the clearance, so two
// obstacles of different sizes with the same clearance read alike but for the radius.
TEST(ObservationTest, RimOffsetsPointAtTheNearestRimPoint) {
  ScenarioConfig cfg = TwoObstaclesOfTwoSizes();
  cfg.obstacle_rim = true;
  Env env(cfg, 1, 0);
  std::vector<float> obs(3 * env.obs_dim());
  env.ResetTo({{0.0f, 0.0f}, {0.3f, 0.9f}, {-0.9f, 0.9f}}, {}, obs.data());
  const float* slots = obs.data() + 6 + 2 * 2;  // USV 0 at the origin
  const float expect[] = {0, -0.3f, 0.05f, 0, 0, 1, 0.4f, 0, 0.1f, 0, 0, 1};
  for (int a = 0; a < 12; ++a) EXPECT_NEAR(slots[a], expect[a], 1e-6f) << "at " << a;

  // On a rim (clearance 0) the offset is the zero vector; the slot stays filled.
  env.ResetTo({{0.4f, 0.0f}, {0.3f, 0.9f}, {-0.9f, 0.9f}}, {}, obs.data());
  EXPECT_NEAR(slots[0], 0.0f, 1e-6f);
  EXPECT_NEAR(slots[1], 0.0f, 1e-6f);
  EXPECT_FLOAT_EQ(slots[5], 1.0f);
}

// obstacle_range: an obstacle farther than the range from its rim leaves its slot empty
// (all zeros, mask 0); one within it is observed as without a range.
TEST(ObservationTest, ObstaclesBeyondTheRangeLeaveTheirSlotEmpty) {
  ScenarioConfig cfg = TwoObstaclesOfTwoSizes();
  const std::vector<Vec2> usvs = {{0.0f, 0.0f}, {0.3f, 0.9f}, {-0.9f, 0.9f}};
  Env all(cfg, 1, 0);
  std::vector<float> seen(3 * all.obs_dim());
  all.ResetTo(usvs, {}, seen.data());
  cfg.obstacle_range = 0.35f;
  Env ranged(cfg, 1, 0);
  std::vector<float> obs(3 * ranged.obs_dim());
  ranged.ResetTo(usvs, {}, obs.data());
  const int slots = 6 + 2 * 2;  // USV 0's obstacle slots
  for (int a = 0; a < 6; ++a) EXPECT_EQ(obs[slots + a], seen[slots + a]) << "near slot at " << a;
  for (int a = 6; a < 12; ++a) EXPECT_EQ(obs[slots + a], 0.0f) << "far slot at " << a;
  EXPECT_FLOAT_EQ(seen[slots + 11], 1.0f);
}

TEST(ObservationTest, PaperRowIsPositionAndThreeDistances) {
  ScenarioConfig cfg = testing::SimpleScenario(2);
  cfg.targets = {{-0.3f, 0.5f}, {0.3f, 0.5f}};
  cfg.static_obstacles = {{{0.3f, -0.4f}, 0.1f}};
  cfg.observation = ScenarioConfig::Observation::kPaper;
  Env env(cfg, 1, 0);
  std::vector<float> obs(2 * 5);
  env.ResetTo({{0.3f, 0.0f}, {-0.3f, 0.0f}}, {}, obs.data());
  EXPECT_FLOAT_EQ(obs[0], 0.3f);
  EXPECT_FLOAT_EQ(obs[1], 0.0f);
  EXPECT_FLOAT_EQ(obs[2], 0.6f);     // d_U
  EXPECT_NEAR(obs[3], 0.3f, 1e-6f);  // d_O: 0.4 to the centre minus radius 0.1
  EXPECT_FLOAT_EQ(obs[4], 0.5f);     // d_T
}

TEST(ObservationTest, SlotsRowsHaveOneSizeForEveryFleetAndMaskTheEmptySlots) {
  ScenarioConfig cfg = testing::SimpleScenario(2);
  cfg.observation = ScenarioConfig::Observation::kSlots;
  cfg.observed_neighbours = 3;
  cfg.observed_obstacles = 1;
  cfg.targets = {{-0.5f, 0.5f}, {0.5f, 0.5f}};
  cfg.target_size = 0.2f;
  cfg.rho_c = 0.5f;
  ASSERT_EQ(ObservationWriter::Dim(cfg), 7 + 9 * 3 + 6);
  ScenarioConfig four = cfg;
  four.num_usvs = 4;
  four.targets = {{-0.6f, 0.5f}, {-0.2f, 0.5f}, {0.2f, 0.5f}, {0.6f, 0.5f}};
  EXPECT_EQ(ObservationWriter::Dim(four), ObservationWriter::Dim(cfg));

  Env env(cfg, 1, 0);
  std::vector<float> obs(2 * env.obs_dim());
  env.ResetTo({{-0.4f, 0.0f}, {0.4f, 0.0f}}, {}, obs.data());
  const float* row = obs.data();  // USV 0 at (-0.4, 0), matched to target 0 (-0.5, 0.5)
  ASSERT_EQ(env.state().assigned[0], 0);
  EXPECT_FLOAT_EQ(row[0], 1.0f);  // a USV
  EXPECT_FLOAT_EQ(row[1], -0.4f);
  EXPECT_FLOAT_EQ(row[5], -0.1f);  // matched target, relative
  EXPECT_FLOAT_EQ(row[6], 0.5f);
  // Other targets: one filled slot (target 1), two empty ones.
  EXPECT_FLOAT_EQ(row[7], 0.9f);
  EXPECT_FLOAT_EQ(row[8], 0.5f);
  EXPECT_FLOAT_EQ(row[9], 1.0f);
  for (int i = 10; i < 16; ++i) EXPECT_EQ(row[i], 0.0f) << i;
  // The obstacle slot is empty (no obstacles).
  for (int i = 16; i < 22; ++i) EXPECT_EQ(row[i], 0.0f) << i;
  // Other USVs: USV 1, 0.8 away (beyond rho_c 0.5: no link), then two empty slots.
  EXPECT_FLOAT_EQ(row[22], 0.8f);
  EXPECT_FLOAT_EQ(row[23], 0.0f);
  EXPECT_FLOAT_EQ(row[26], 0.0f);  // link
  EXPECT_FLOAT_EQ(row[27], 1.0f);  // mask
  for (int i = 28; i < 40; ++i) EXPECT_EQ(row[i], 0.0f) << i;
}

TEST(ObservationTest, SlotsKeepTheNearestNeighboursWhenTheFleetHasMore) {
  ScenarioConfig cfg = testing::SimpleScenario(4);
  cfg.observation = ScenarioConfig::Observation::kSlots;
  cfg.observed_neighbours = 1;
  cfg.observed_obstacles = 0;
  cfg.targets = {{-0.6f, 0.5f}, {-0.2f, 0.5f}, {0.2f, 0.5f}, {0.6f, 0.5f}};
  cfg.target_size = 0.15f;
  Env env(cfg, 1, 0);
  std::vector<float> obs(4 * env.obs_dim());
  env.ResetTo({{0.0f, 0.0f}, {0.9f, 0.0f}, {0.0f, -0.3f}, {-0.6f, 0.0f}}, {}, obs.data());
  const float* row = obs.data();
  ASSERT_EQ(env.obs_dim(), 7 + 9);
  // The nearest other USV of USV 0 is USV 2, 0.3 below it, within rho_c.
  EXPECT_FLOAT_EQ(row[10], 0.0f);
  EXPECT_FLOAT_EQ(row[11], -0.3f);
  EXPECT_FLOAT_EQ(row[14], 1.0f);  // link
  EXPECT_FLOAT_EQ(row[15], 1.0f);  // mask
}

// own_position: WALLS swaps the own position for how near the walls are, so the rest of the
// row is the ABSOLUTE one's and a USV in mid-arena reads 0 wherever it is.
TEST(ObservationTest, WallsReplaceTheOwnPositionAndNothingElse) {
  ScenarioConfig cfg = testing::SimpleScenario(3);
  cfg.observation = ScenarioConfig::Observation::kSlots;
  cfg.observed_neighbours = 2;
  cfg.observed_obstacles = 0;
  cfg.targets = {{-0.5f, 0.5f}, {0.0f, 0.5f}, {0.5f, 0.5f}};
  cfg.target_size = 0.15f;
  ScenarioConfig walls = cfg;
  walls.wall_features = true;
  walls.wall_range = 0.3f;
  const std::vector<Vec2> pos = {{0.85f, -0.95f}, {0.1f, 0.2f}, {-0.4f, -0.75f}};
  Env a(cfg, 1, 0), b(walls, 1, 0);
  std::vector<float> oa(3 * a.obs_dim()), ob(oa.size());
  a.ResetTo(pos, {}, oa.data());
  b.ResetTo(pos, {}, ob.data());
  const int d = a.obs_dim();
  // 0.15 m from the right wall: 1 - 0.15 / 0.3; 0.05 m from the bottom one: -(1 - 0.05 / 0.3).
  EXPECT_NEAR(ob[1], 0.5f, 1e-5f);
  EXPECT_NEAR(ob[2], -(1.0f - 0.05f / 0.3f), 1e-5f);
  EXPECT_EQ(ob[d + 1], 0.0f);  // mid-arena
  EXPECT_EQ(ob[d + 2], 0.0f);
  EXPECT_EQ(ob[2 * d + 1], 0.0f);
  EXPECT_NEAR(ob[2 * d + 2], -(1.0f - 0.25f / 0.3f), 1e-5f);
  for (int i = 0; i < 3; ++i) {
    for (int f = 0; f < d; ++f) {
      if (f == 1 || f == 2) continue;
      EXPECT_EQ(oa[i * d + f], ob[i * d + f]) << "USV " << i << " feature " << f;
    }
  }
}

}  // namespace
}  // namespace flotilla::sim
