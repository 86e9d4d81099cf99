#include "sim/env.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sim/apf_controller.h"
#include "tests/sim/test_worlds.h"

namespace flotilla::sim {
namespace {

// Holds the buffers one Env needs.
struct Harness {
  explicit Harness(const ScenarioConfig& c, uint64_t seed = 1)
      : cfg(c), env(cfg, seed, 0), obs(c.num_usvs * env.obs_dim()), rewards(c.num_usvs) {}
  StepResult Step(std::vector<float> actions) {
    return env.Step(actions.data(), obs.data(), rewards.data());
  }
  ScenarioConfig cfg;
  Env env;
  std::vector<float> obs, rewards;
};

TEST(EnvTest, DynamicsFollowEquationOneWithDampingAndSpeedCap) {
  ScenarioConfig cfg = testing::SimpleScenario(1);
  cfg.damping = 0.0f;
  cfg.max_speed = 0.0f;
  Harness h(cfg);
  h.env.ResetTo({{0.0f, 0.0f}}, {}, h.obs.data());
  // F = 2 * a, m = 1, dt = 0.1: the position moves with the old velocity.
  h.Step({1.0f, -0.5f});
  EXPECT_FLOAT_EQ(h.env.state().pos[0].x, 0.0f);
  EXPECT_FLOAT_EQ(h.env.state().vel[0].x, 0.2f);
  EXPECT_FLOAT_EQ(h.env.state().vel[0].y, -0.1f);
  h.Step({1.0f, -0.5f});
  EXPECT_FLOAT_EQ(h.env.state().pos[0].x, 0.02f);
  EXPECT_FLOAT_EQ(h.env.state().vel[0].x, 0.4f);

  cfg.damping = 0.25f;
  cfg.max_speed = 0.3f;
  Harness d(cfg);
  d.env.ResetTo({{0.0f, 0.0f}}, {}, d.obs.data());
  d.Step({7.0f, 0.0f});  // clipped to 1
  EXPECT_FLOAT_EQ(d.env.state().vel[0].x, 0.2f);
  d.Step({1.0f, 0.0f});  // 0.75 * 0.2 + 0.2 = 0.35, capped at 0.3
  EXPECT_FLOAT_EQ(d.env.state().vel[0].x, 0.3f);
  EXPECT_NEAR(d.env.metrics().path_length[0], 0.02f, 1e-6f);
}

TEST(EnvTest, UsvsStartApartNearTheStartPoint) {
  ScenarioConfig cfg = testing::LoadDeployConfig("paper_4usv.textproto");
  Harness h(cfg);
  for (int ep = 0; ep < 50; ++ep) {
    h.env.Reset(h.obs.data());
    const WorldState& w = h.env.state();
    for (int i = 0; i < cfg.num_usvs; ++i) {
      EXPECT_LE(Distance(w.pos[i], cfg.start), cfg.start_jitter + 1e-6f);
      for (int j = 0; j < i; ++j) EXPECT_GE(Distance(w.pos[i], w.pos[j]), 2 * cfg.usv_size);
    }
  }
}

TEST(EnvTest, DynamicObstaclesMoveToNewPlacesEveryEpisodeAndStaticOnesStay) {
  ScenarioConfig cfg = testing::LoadDeployConfig("paper_4usv.textproto");
  Harness h(cfg);
  h.env.Reset(h.obs.data());
  const std::vector<Obstacle> first = h.env.state().obstacles;
  h.env.Reset(h.obs.data());
  const std::vector<Obstacle>& second = h.env.state().obstacles;
  ASSERT_EQ(first.size(), 3u);  // paper_4usv: two static, one dynamic
  for (size_t o = 0; o < first.size(); ++o) {
    if (first[o].dynamic) {
      EXPECT_GT(Distance(first[o].pos, second[o].pos), 1e-3f);
      for (const Vec2& t : h.env.state().targets) {
        EXPECT_GE(Distance(second[o].pos, t), second[o].radius + cfg.target_size - 1e-6f);
      }
    } else {
      EXPECT_EQ(first[o].pos.x, second[o].pos.x);
      EXPECT_EQ(first[o].pos.y, second[o].pos.y);
    }
  }
}

TEST(EnvTest, DynamicObstaclesRelocateEveryNStepsAwayFromTheUsvs) {
  ScenarioConfig cfg = testing::SimpleScenario(2);
  cfg.num_dynamic_obstacles = 2;
  cfg.obstacle_size = 0.1f;
  cfg.relocate_every = 5;
  cfg.drift_speed = 0.0f;
  Harness h(cfg);
  h.env.Reset(h.obs.data());
  std::vector<Obstacle> before = h.env.state().obstacles;
  for (int step = 1; step <= 10; ++step) {
    h.Step({0, 0, 0, 0});
    const std::vector<Obstacle>& now = h.env.state().obstacles;
    const bool moved = Distance(now[0].pos, before[0].pos) > 1e-6f;
    EXPECT_EQ(moved, step % 5 == 0) << "step " << step;
    if (moved) {
      for (const Obstacle& o : now) {
        for (const Vec2& p : h.env.state().pos) {
          EXPECT_GE(Distance(o.pos, p), o.radius + cfg.usv_size + cfg.sigma - 1e-6f);
        }
      }
    }
    before = now;
  }
}

TEST(EnvTest, DriftingObstaclesBounceAndStayInTheArena) {
  ScenarioConfig cfg = testing::SimpleScenario(1);
  cfg.num_dynamic_obstacles = 1;
  cfg.obstacle_size = 0.1f;
  cfg.drift_speed = 0.5f;
  cfg.max_steps = 100000;
  Harness h(cfg);
  h.env.Reset(h.obs.data());
  const float lim = cfg.arena_half_width - cfg.obstacle_size;
  int flips = 0;
  Vec2 v = h.env.state().obstacles[0].vel;
  EXPECT_NEAR(Norm(v), 0.5f, 1e-5f);
  for (int s = 0; s < 2000; ++s) {
    h.Step({0, 0});
    const Obstacle& o = h.env.state().obstacles[0];
    EXPECT_LE(std::fabs(o.pos.x), lim + 1e-5f);
    EXPECT_LE(std::fabs(o.pos.y), lim + 1e-5f);
    flips += (o.vel.x != v.x) + (o.vel.y != v.y);
    v = o.vel;
  }
  EXPECT_GT(flips, 10);
}

TEST(EnvTest, SuccessNeedsEveryTargetHeldAndCanEndTheEpisode) {
  ScenarioConfig cfg = testing::SimpleScenario(2);
  Harness h(cfg);
  h.env.ResetTo({cfg.targets[0], cfg.targets[1]}, {}, h.obs.data());
  StepResult r = h.Step({0, 0, 0, 0});
  EXPECT_TRUE(h.env.last_info().success);
  EXPECT_FALSE(r.done());
  // Both USVs in one target: not a success.
  h.env.ResetTo({cfg.targets[0], cfg.targets[0] + Vec2{0.1f, 0.0f}}, {}, h.obs.data());
  h.Step({0, 0, 0, 0});
  EXPECT_FALSE(h.env.last_info().success);

  cfg.end_on_success = true;
  Harness e(cfg);
  e.env.ResetTo({cfg.targets[1], cfg.targets[0]}, {}, e.obs.data());
  r = e.Step({0, 0, 0, 0});
  EXPECT_TRUE(r.terminal);
  EXPECT_FALSE(r.truncated);
  EXPECT_TRUE(e.env.metrics().success);
  EXPECT_EQ(e.env.metrics().steps_to_success, 1);
}

// Two USVs cross over to each other's targets: the matching follows them at margin 0 (the
// paper's rule) and within the margin stays as it was, so neither is paid for the other's target.
TEST(EnvTest, TheMatchingChangesOnlyWhenItShortensByMoreThanTheReassignMargin) {
  for (const float margin : {0.0f, 1.0f}) {
    ScenarioConfig cfg = testing::SimpleScenario(2);  // targets (-0.3, 0.5) and (0.3, 0.5)
    cfg.max_steps = 500;
    cfg.reassign_margin = margin;
    Harness h(cfg);
    h.env.ResetTo({{-0.3f, 0.2f}, {0.3f, 0.8f}}, {}, h.obs.data());
    ASSERT_EQ(h.env.state().assigned[0], 0);
    ASSERT_EQ(h.env.state().assigned[1], 1);
    int steps = 0;
    while (h.env.state().pos[0].x < 0.3f && steps++ < 200) h.Step({1, 0, -1, 0});
    ASSERT_GE(h.env.state().pos[0].x, 0.3f) << "the USVs never crossed";
    ASSERT_LE(h.env.state().pos[1].x, -0.3f);
    // Crossed: the swapped matching is 0.74 m shorter in total than the one they started with.
    const int expected0 = margin < 0.74f ? 1 : 0;
    EXPECT_EQ(h.env.state().assigned[0], expected0) << "margin " << margin;
    EXPECT_EQ(h.env.state().assigned[1], 1 - expected0) << "margin " << margin;
    // A new episode takes the shortest matching whatever the margin.
    h.env.ResetTo({{0.3f, 0.2f}, {-0.3f, 0.8f}}, {}, h.obs.data());
    EXPECT_EQ(h.env.state().assigned[0], 1);
  }
}

TEST(EnvTest, TruncatesAtMaxStepsAndCountsEpisodeMetrics) {
  ScenarioConfig cfg = testing::SimpleScenario(2);
  cfg.max_steps = 7;
  Harness h(cfg);
  // Start in contact: a collision every step while they stay together.
  h.env.ResetTo({{0.0f, 0.0f}, {0.05f, 0.0f}}, {}, h.obs.data());
  StepResult r;
  int steps = 0;
  do {
    r = h.Step({0, 0, 0, 0});
    ++steps;
  } while (!r.done());
  EXPECT_EQ(steps, 7);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminal);
  const EpisodeMetrics& m = h.env.metrics();
  EXPECT_EQ(m.steps, 7);
  EXPECT_EQ(m.usv_collisions, 7);
  EXPECT_FALSE(m.success);
  EXPECT_EQ(m.steps_to_success, -1);
  EXPECT_NEAR(
      m.usv_return[0] + m.usv_return[1],
      m.component_return[0] + m.component_return[1] + m.component_return[2] + m.component_return[3],
      1e-4f);
}

TEST(EnvTest, AssignmentFollowsTheClosestTotalMatching) {
  ScenarioConfig cfg = testing::SimpleScenario(2);  // targets at x = -0.3 and 0.3
  Harness h(cfg);
  h.env.ResetTo({{0.35f, 0.3f}, {-0.35f, 0.3f}}, {}, h.obs.data());
  EXPECT_EQ(h.env.state().assigned[0], 1);
  EXPECT_EQ(h.env.state().assigned[1], 0);
}

TEST(EnvTest, SoftContactPushesOverlappingUsvsApart) {
  ScenarioConfig cfg = testing::LoadDeployConfig("mpe_simple_spread.textproto");
  cfg.num_usvs = 2;
  Harness h(cfg);
  h.env.ResetTo({{0.0f, 0.0f}, {0.2f, 0.0f}}, {{0.5f, 0.5f}, {-0.5f, 0.5f}}, h.obs.data());
  h.Step({0, 0, 0, 0});
  EXPECT_LT(h.env.state().vel[0].x, -0.5f);
  EXPECT_GT(h.env.state().vel[1].x, 0.5f);
  EXPECT_FLOAT_EQ(h.env.state().vel[0].x, -h.env.state().vel[1].x);
}

// action_base: APF with zero corrections is APF: step for step the episode the APF controller
// runs on the scenario without it (also in an episode's own frame); a correction changes it.
TEST(EnvTest, ZeroCorrectionsOnTheApfBaseRunApfsEpisode) {
  for (const char* name : {"paper_4usv.textproto", "any_fleet/side_8usv.textproto"}) {
    const ScenarioConfig plain = testing::LoadDeployConfig(name).Member(0);
    ScenarioConfig residual = plain;
    residual.residual_apf = true;
    residual.residual_scale = 0.5f;
    Harness apf_run(plain, 5), zero_run(residual, 5), pushed_run(residual, 5);
    apf_run.env.Reset(apf_run.obs.data());
    zero_run.env.Reset(zero_run.obs.data());
    pushed_run.env.Reset(pushed_run.obs.data());
    const int k = plain.num_usvs;
    ApfController apf;
    std::vector<float> actions(2 * static_cast<size_t>(k));
    bool pushed_apart = false;
    for (int t = 0; t < plain.max_steps; ++t) {
      apf.Act(apf_run.env, apf_run.obs.data(), actions.data());
      const StepResult done = apf_run.Step(actions);
      zero_run.Step(std::vector<float>(actions.size(), 0.0f));
      std::vector<float> push(actions.size(), 0.0f);
      for (int i = 0; i < k; ++i) push[2 * static_cast<size_t>(i)] = 1.0f;
      pushed_run.Step(push);
      for (int i = 0; i < k; ++i) {
        ASSERT_EQ(zero_run.env.state().pos[i].x, apf_run.env.state().pos[i].x) << name << " " << t;
        ASSERT_EQ(zero_run.env.state().pos[i].y, apf_run.env.state().pos[i].y) << name << " " << t;
        pushed_apart |= pushed_run.env.state().pos[i].x != apf_run.env.state().pos[i].x;
      }
      ASSERT_EQ(zero_run.rewards, apf_run.rewards) << name << " " << t;
      if (done.done()) break;
    }
    EXPECT_TRUE(pushed_apart) << name;
  }
}

// obstacle_shield: a USV driven at full force straight at an obstacle hits it without the
// shield and never touches it with the shield (it is slowed and turned round it, as APF
// is); driven away from every obstacle it moves exactly as without the shield.
TEST(EnvTest, ObstacleShieldStopsAUsvDrivenAtAnObstacle) {
  ScenarioConfig plain = testing::SimpleScenario(1);
  plain.static_obstacles = {{Vec2{0.0f, 0.0f}, 0.25f}};
  ScenarioConfig shielded = plain;
  shielded.obstacle_shield = true;
  for (const float push : {1.0f, -1.0f}) {
    Harness bare(plain), shield(shielded);
    bare.env.ResetTo({{0.0f, -0.6f}}, {}, bare.obs.data());
    shield.env.ResetTo({{0.0f, -0.6f}}, {}, shield.obs.data());
    int bare_hits = 0, shield_hits = 0;
    float closest = INFINITY;
    for (int t = 0; t < 30; ++t) {
      bare.Step({0.0f, push});
      shield.Step({0.0f, push});
      bare_hits += bare.env.last_info().obstacle_collisions;
      shield_hits += shield.env.last_info().obstacle_collisions;
      closest = std::min(closest, Norm(shield.env.state().pos[0]));
      if (push < 0.0f) {
        ASSERT_EQ(shield.env.state().pos[0].y, bare.env.state().pos[0].y) << t;
        ASSERT_EQ(shield.env.state().vel[0].y, bare.env.state().vel[0].y) << t;
      }
    }
    if (push > 0.0f) {
      EXPECT_GT(bare_hits, 0);
      EXPECT_EQ(shield_hits, 0);
      EXPECT_GT(closest, 0.25f + plain.usv_size);
    }
  }
}

}  // namespace
}  // namespace flotilla::sim
