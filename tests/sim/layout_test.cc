// Layouts drawn per episode (start_region, target_region, obstacle_region): where they land,
// that they change between episodes and repeat for a seed, and how bad settings are named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sim/comm_graph.h"
#include "sim/env.h"
#include "sim/scenario.h"

namespace flotilla::sim {
namespace {

const char kRegions[] =
    "num_usvs: 5\n"
    "start_jitter: 0.2\n"
    "target_size: 0.12\n"
    "start_region { min { x: -0.7 y: -0.7 } max { x: 0.7 y: -0.4 } }\n"
    "target_region { min { x: -0.8 y: 0.3 } max { x: 0.8 y: 0.8 } }\n"
    "target_spacing: 0.28\n"
    "obstacle_region { min { x: -0.8 y: -0.2 } max { x: 0.8 y: 0.2 } }\n"
    "static_obstacles { radius: 0.15 }\n"
    "static_obstacles { radius: 0.1 }\n"
    "num_dynamic_obstacles: 1\n";

ScenarioConfig Load(const std::string& text) {
  Result<ScenarioConfig> r = ScenarioFromText(text, "s.textproto");
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.value();
}

// The validation message of a scenario that must not load.
std::string LoadError(const std::string& text) {
  Result<ScenarioConfig> r = ScenarioFromText(text, "s.textproto");
  EXPECT_FALSE(r.ok()) << text;
  return r.ok() ? std::string() : r.status().message();
}

bool InBox(Vec2 p, Vec2 lo, Vec2 hi) {
  return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y;
}

TEST(LayoutTest, EveryEpisodeDrawsItsStartTargetsAndObstaclesInTheirRegionsAndApart) {
  const ScenarioConfig cfg = Load(kRegions);
  Env env(cfg, 3, 0);
  std::vector<float> obs(static_cast<size_t>(cfg.num_usvs) * env.obs_dim());
  std::vector<Vec2> first_targets;
  int moved = 0;
  for (int episode = 0; episode < 200; ++episode) {
    env.Reset(obs.data());
    const WorldState& w = env.state();
    ASSERT_TRUE(InBox(w.start, {-0.7f, -0.7f}, {0.7f, -0.4f}));
    for (int i = 0; i < cfg.num_usvs; ++i) {
      ASSERT_LE(Distance(w.pos[i], w.start), cfg.start_jitter + 1e-5f);
      ASSERT_TRUE(InBox(w.targets[i], {-0.8f, 0.3f}, {0.8f, 0.8f}));
      for (int j = 0; j < i; ++j) ASSERT_GE(Distance(w.targets[i], w.targets[j]), 0.28f - 1e-5f);
    }
    for (int o = 0; o < 2; ++o) {
      const Obstacle& ob = w.obstacles[o];
      ASSERT_FALSE(ob.dynamic);
      ASSERT_TRUE(InBox(ob.pos, {-0.8f, -0.2f}, {0.8f, 0.2f}));
      for (const Vec2& t : w.targets) ASSERT_GE(Distance(ob.pos, t), ob.radius + cfg.target_size);
      ASSERT_GE(Distance(ob.pos, w.start), ob.radius + cfg.start_jitter + cfg.usv_size);
    }
    ASSERT_GE(Distance(w.obstacles[0].pos, w.obstacles[1].pos), 0.25f);
    if (episode == 0) first_targets = w.targets;
    moved += w.targets[0].x != first_targets[0].x ? 1 : 0;
  }
  EXPECT_GT(moved, 190);
  // The same seed and env index draw the same layouts.
  Env a(cfg, 9, 4), b(cfg, 9, 4);
  std::vector<float> obs_b(obs.size());
  for (int episode = 0; episode < 5; ++episode) {
    a.Reset(obs.data());
    b.Reset(obs_b.data());
    EXPECT_EQ(obs, obs_b);
    EXPECT_EQ(a.state().obstacles[1].pos.y, b.state().obstacles[1].pos.y);
  }
}

// obstacles_on_path puts each drawn obstacle between the start and one of the targets, so a
// drawn layout has something to go around; without it, obstacles anywhere in the region
// rarely do.
TEST(LayoutTest, ObstaclesOnThePathLieBetweenTheStartAndATarget) {
  const std::string open =
      "num_usvs: 4\nstart_jitter: 0.2\ntarget_size: 0.12\n"
      "start_region { min { x: -0.6 y: -0.6 } max { x: 0.6 y: 0.6 } }\n"
      "target_region { min { x: -0.85 y: -0.85 } max { x: 0.85 y: 0.85 } }\n"
      "obstacle_region { min { x: -0.8 y: -0.8 } max { x: 0.8 y: 0.8 } }\n"
      "static_obstacles { radius: 0.15 }\nstatic_obstacles { radius: 0.15 }\n";
  // Whether c is 40-60 % of the way from the start to some target, within r of the line.
  auto on_a_path = [](const WorldState& w, Vec2 c, float r) {
    for (const Vec2& t : w.targets) {
      const Vec2 d = t - w.start, e = c - w.start;
      const float len2 = Norm2(d);
      const float along = (e.x * d.x + e.y * d.y) / len2;
      const float side = std::abs(e.x * d.y - e.y * d.x) / std::sqrt(len2);
      if (along >= 0.4f - 1e-4f && along <= 0.6f + 1e-4f && side <= r + 1e-4f) return true;
    }
    return false;
  };
  for (const bool on_path : {false, true}) {
    const ScenarioConfig cfg = Load(open + (on_path ? "obstacles_on_path: true\n" : ""));
    Env env(cfg, 5, 0);
    std::vector<float> obs(static_cast<size_t>(cfg.num_usvs) * env.obs_dim());
    int between = 0;
    for (int episode = 0; episode < 200; ++episode) {
      env.Reset(obs.data());
      const WorldState& w = env.state();
      for (int o = 0; o < 2; ++o) {
        const Obstacle& ob = w.obstacles[o];
        ASSERT_TRUE(InBox(ob.pos, {-0.8f, -0.8f}, {0.8f, 0.8f})) << episode;
        between += on_a_path(w, ob.pos, ob.radius) ? 1 : 0;
      }
    }
    if (on_path) {
      EXPECT_GT(between, 360) << "of 400 drawn obstacles";
    } else {
      EXPECT_LT(between, 200) << "of 400 drawn obstacles";
    }
  }
  // It draws obstacles per episode only.
  Result<ScenarioConfig> r = ScenarioFromText(
      "num_usvs: 2\ntargets { x: 0.5 y: 0.5 }\ntargets { x: -0.5 y: 0.5 }\n"
      "obstacles_on_path: true\n",
      "s.textproto");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("obstacles_on_path: draws obstacles per episode"),
            std::string::npos)
      << r.status().message();
}

// min_obstacle_radius draws each obstacle's size as well as its place, every episode; the
// placement keeps the drawn size clear of the targets and the start.
TEST(LayoutTest, DrawnObstacleRadiiSpanTheirRangeAndStayClear) {
  const ScenarioConfig cfg = Load(std::string(kRegions) + "min_obstacle_radius: 0.05\n");
  Env env(cfg, 7, 0);
  std::vector<float> obs(static_cast<size_t>(cfg.num_usvs) * env.obs_dim());
  float lo[2] = {1.0f, 1.0f}, hi[2] = {0.0f, 0.0f};
  const float top[2] = {0.15f, 0.1f};
  for (int episode = 0; episode < 200; ++episode) {
    env.Reset(obs.data());
    const WorldState& w = env.state();
    for (int o = 0; o < 2; ++o) {
      const Obstacle& ob = w.obstacles[o];
      ASSERT_GE(ob.radius, 0.05f);
      ASSERT_LE(ob.radius, top[o]);
      lo[o] = std::min(lo[o], ob.radius);
      hi[o] = std::max(hi[o], ob.radius);
      for (const Vec2& t : w.targets) ASSERT_GE(Distance(ob.pos, t), ob.radius + cfg.target_size);
      ASSERT_GE(Distance(ob.pos, w.start), ob.radius + cfg.start_jitter + cfg.usv_size);
    }
  }
  for (int o = 0; o < 2; ++o) {
    EXPECT_LT(lo[o], 0.06f) << "obstacle " << o;
    EXPECT_GT(hi[o], top[o] - 0.01f) << "obstacle " << o;
  }
  // The dynamic obstacle keeps obstacle_size.
  EXPECT_EQ(env.state().obstacles[2].radius, cfg.obstacle_size);

  EXPECT_NE(LoadError(std::string(kRegions) + "min_obstacle_radius: 0.12\n")
                .find("min_obstacle_radius: must not exceed static_obstacles[1]'s radius"),
            std::string::npos);
  EXPECT_NE(
      LoadError("num_usvs: 2 targets { x: 0.5 y: 0.5 } targets { x: -0.5 y: 0.5 } "
                "static_obstacles { center { x: 0 y: 0 } radius: 0.2 } min_obstacle_radius: 0.1")
          .find("min_obstacle_radius: draws radii per episode: it needs obstacle_region"),
      std::string::npos);
}

// In a target region much wider than rho_c, independent draws would often put targets out of
// radio range of all the others (two points of a 1.5 m square are further apart than 0.9 m
// about a third of the time); every drawn set must be connected at rho_c.
TEST(LayoutTest, DrawnTargetsAreConnectedAtTheCommunicationRange) {
  for (int k : {2, 4, 8}) {
    const ScenarioConfig cfg =
        Load("num_usvs: " + std::to_string(k) +
             "\nstart_jitter: 0.3\ntarget_size: 0.1\ntarget_spacing: 0.22\n"
             "start_region { min { x: -0.5 y: -0.5 } max { x: 0.5 y: 0.5 } }\n"
             "target_region { min { x: -0.85 y: -0.85 } max { x: 0.85 y: 0.85 } }\n");
    Env env(cfg, 11, 0);
    std::vector<float> obs(static_cast<size_t>(cfg.num_usvs) * env.obs_dim());
    float widest = 0.0f;
    for (int episode = 0; episode < 300; ++episode) {
      env.Reset(obs.data());
      const WorldState& w = env.state();
      CommGraph g;
      g.Build(w.targets.data(), k, cfg.rho_c);
      ASSERT_TRUE(g.connected()) << "K = " << k << ", episode " << episode;
      for (int i = 0; i < k; ++i) {
        for (int j = 0; j < i; ++j) widest = std::max(widest, Distance(w.targets[i], w.targets[j]));
      }
    }
    // Connected, not bunched: larger sets still spread beyond one radio range (two targets
    // are within it by the rule).
    EXPECT_GT(widest, k > 2 ? cfg.rho_c : 0.8f * cfg.rho_c) << "K = " << k;
  }
}

TEST(LayoutTest, ABadRegionSettingIsNamedWithWhatToDo) {
  const std::string base = kRegions;
  EXPECT_NE(LoadError(base + "start { x: 0.1 }\n").find("start: start_region draws"),
            std::string::npos);
  EXPECT_NE(LoadError(base + "targets { x: 0.1 }\n").find("target_region: draws the targets"),
            std::string::npos);
  EXPECT_NE(LoadError(base + "static_obstacles { center { x: 0.5 } }\n").find("remove its center"),
            std::string::npos);
  std::string close = base;
  close.replace(close.find("0.28"), 4, "0.2");
  EXPECT_NE(LoadError(close).find("target_spacing: must be at least"), std::string::npos);
  EXPECT_NE(LoadError("num_usvs: 8 target_size: 0.12 target_region { min { x: 0 y: 0.5 } max { x: "
                      "0.3 y: 0.6 } }")
                .find("too small for num_usvs"),
            std::string::npos);
  EXPECT_NE(LoadError("num_usvs: 2 start_jitter: 0.1 start_region { min { x: -0.95 } max { x: 0 } }"
                      " random_targets: true")
                .find("start_region: must lie inside the arena"),
            std::string::npos);
  EXPECT_NE(
      LoadError("num_usvs: 2 random_targets: true start_region { min { x: 0.5 } max { x: 0 } }")
          .find("min must not exceed max"),
      std::string::npos);
  EXPECT_NE(LoadError("num_usvs: 2 random_targets: true obstacle_region { max { x: 0.5 } }")
                .find("give their radii"),
            std::string::npos);
}

}  // namespace
}  // namespace flotilla::sim
