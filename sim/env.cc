#include "sim/env.h"

#include <algorithm>
#include <cmath>

#include "common/rng_streams.h"
#include "sim/apf.h"
#include "sim/fixed_count.h"
#include "sim/reward.h"

namespace flotilla::sim {
namespace {

// Rejection sampling gives up after this many draws and keeps the clearest one, so a crowded
// but valid scenario can never hang a step.
constexpr int kPlacementTries = 512;
// logaddexp(0, x) for x below this contributes < 1e-13 of the contact force: skip it.
constexpr float kNegligibleContact = -30.0f;

float Clip(float a) { return std::min(1.0f, std::max(-1.0f, a)); }

}  // namespace

Env::Env(const ScenarioConfig& cfg, uint64_t seed, uint64_t index)
    : cfg_(cfg),
      rng_(seed, rng_stream::Env(index)),
      obs_(cfg),
      force_(cfg.num_usvs),
      cost_(static_cast<size_t>(cfg.num_usvs) * cfg.num_usvs),
      matching_(cfg.num_usvs),
      base_(cfg.residual_apf ? 2 * static_cast<size_t>(cfg.num_usvs) : 0) {
  const int k = cfg.num_usvs;
  world_.pos.resize(k);
  world_.vel.resize(k);
  world_.assigned.resize(k);
  world_.targets = cfg.targets;
  world_.targets.resize(k);
  for (const Circle& c : cfg.static_obstacles) {
    world_.obstacles.push_back({c.center, c.radius, {}, false});
  }
  for (int i = 0; i < cfg.num_dynamic_obstacles; ++i) {
    world_.obstacles.push_back({{}, cfg.obstacle_size, {}, true});
  }
  if (cfg.canonical_frame) framed_ = world_;
}

void Env::PlaceTargets() {
  const float hw = cfg_.arena_half_width;
  if (cfg_.kind == ScenarioConfig::Kind::kMpeSimpleSpread) {
    for (Vec2& t : world_.targets) t = {rng_.Uniform(-hw, hw), rng_.Uniform(-hw, hw)};
    return;
  }
  const float ts = cfg_.target_size;
  Region box = cfg_.target_region;
  if (!box.set) box = {{-hw + ts, -hw + ts}, {hw - ts, hw - ts}, true};
  // Static obstacles placed per episode come after the targets and keep clear of them.
  const bool fixed_obstacles = !cfg_.obstacle_region.set;
  for (int i = 0; i < cfg_.num_usvs; ++i) {
    Vec2 c;
    for (int attempt = 0; attempt < kPlacementTries; ++attempt) {
      c = {rng_.Uniform(box.min.x, box.max.x), rng_.Uniform(box.min.y, box.max.y)};
      bool clear = Distance(c, world_.start) >= ts + cfg_.start_jitter + cfg_.usv_size;
      // Each target within rho_c of one drawn before it: a fleet on its targets can keep
      // radio contact, so the task (and the reward's cut-off penalty) can be met at once.
      bool linked = i == 0;
      for (int j = 0; j < i && clear; ++j) {
        const float d = Distance(c, world_.targets[j]);
        clear = d >= cfg_.target_spacing;
        linked = linked || d <= cfg_.rho_c;
      }
      clear = clear && linked;
      for (size_t o = 0; fixed_obstacles && o < cfg_.static_obstacles.size(); ++o) {
        const Circle& ob = cfg_.static_obstacles[o];
        clear = clear && Distance(c, ob.center) >= ob.radius + ts;
      }
      if (clear) break;
    }
    world_.targets[i] = c;
  }
}

void Env::PlaceStaticObstacles() {
  const Region& box = cfg_.obstacle_region;
  for (size_t i = 0; i < cfg_.static_obstacles.size(); ++i) {
    Obstacle& ob = world_.obstacles[i];
    // Drawn only when asked, so that layouts without it keep their seeded streams.
    if (cfg_.min_obstacle_radius > 0.0f) {
      ob.radius = rng_.Uniform(cfg_.min_obstacle_radius, cfg_.static_obstacles[i].radius);
    }
    const float r = ob.radius;
    // Smallest margin by which c misses the targets, the start area and the obstacles placed.
    auto clearance = [&](Vec2 c) {
      float worst = Distance(c, world_.start) - (r + cfg_.start_jitter + cfg_.usv_size);
      for (const Vec2& t : world_.targets) {
        worst = std::min(worst, Distance(c, t) - (r + cfg_.target_size));
      }
      for (size_t o = 0; o < i; ++o) {
        worst = std::min(worst,
                         Distance(c, world_.obstacles[o].pos) - (r + world_.obstacles[o].radius));
      }
      return worst;
    };
    auto draw = [&]() -> Vec2 {
      if (!cfg_.obstacles_on_path) {
        return {rng_.Uniform(box.min.x, box.max.x), rng_.Uniform(box.min.y, box.max.y)};
      }
      const Vec2 t = world_.targets[static_cast<size_t>(
          std::min(cfg_.num_usvs - 1, static_cast<int>(rng_.Uniform(0.0f, 1.0f) * cfg_.num_usvs)))];
      const Vec2 d = t - world_.start;
      const float len = std::max(1e-6f, Norm(d));
      const float along = rng_.Uniform(0.4f, 0.6f), side = rng_.Uniform(-r, r);
      // Kept inside the region, as a uniform draw is.
      return {std::clamp(world_.start.x + along * d.x - side * d.y / len, box.min.x, box.max.x),
              std::clamp(world_.start.y + along * d.y + side * d.x / len, box.min.y, box.max.y)};
    };
    // Crowded: the clearest draw rather than the last one.
    float best = -INFINITY;
    for (int attempt = 0; attempt < kPlacementTries && best < 0.0f; ++attempt) {
      const Vec2 c = draw();
      const float cl = clearance(c);
      if (cl > best) {
        best = cl;
        ob.pos = c;
      }
    }
  }
}

void Env::PlaceUsvs() {
  const int k = cfg_.num_usvs;
  const float hw = cfg_.arena_half_width;
  if (cfg_.kind == ScenarioConfig::Kind::kMpeSimpleSpread) {
    for (int i = 0; i < k; ++i) world_.pos[i] = {rng_.Uniform(-hw, hw), rng_.Uniform(-hw, hw)};
    return;
  }
  const float j = cfg_.start_jitter;
  for (int i = 0; i < k; ++i) {
    Vec2 p;
    for (int attempt = 0; attempt < kPlacementTries; ++attempt) {
      // Uniform in the disc of radius start_jitter around the start point.
      const float r = j * std::sqrt(rng_.Uniform());
      const float a = rng_.Uniform(0.0f, 6.2831853f);
      p = {world_.start.x + r * std::cos(a), world_.start.y + r * std::sin(a)};
      bool clear = true;
      for (int o = 0; o < i && clear; ++o) {
        clear = Distance(p, world_.pos[o]) >= 2.0f * cfg_.usv_size;
      }
      if (clear) break;
    }
    world_.pos[i] = p;
  }
}

void Env::PlaceDynamicObstacles(bool avoid_usvs) {
  const float hw = cfg_.arena_half_width;
  const size_t first = cfg_.static_obstacles.size();
  const float keep_off_usv = cfg_.usv_size + cfg_.sigma;
  for (size_t i = first; i < world_.obstacles.size(); ++i) {
    Obstacle& ob = world_.obstacles[i];
    const float r = ob.radius;
    const float margin = std::min(r, hw * 0.5f);
    // Smallest margin by which candidate c misses what it must avoid (negative: overlap).
    // With `any_miss`, it returns at the first overlap: enough to reject, and cheap.
    auto clearance = [&](Vec2 c, bool any_miss) {
      float worst = INFINITY;
      auto need = [&](Vec2 other, float gap) {
        const float d2 = Norm2(c - other);
        if (any_miss) {
          if (d2 < gap * gap) worst = -1.0f;
        } else {
          worst = std::min(worst, std::sqrt(d2) - gap);
        }
        return !(any_miss && worst < 0.0f);
      };
      for (const Vec2& t : world_.targets) {
        if (!need(t, r + cfg_.target_size)) return worst;
      }
      if (avoid_usvs) {
        for (const Vec2& p : world_.pos) {
          if (!need(p, r + keep_off_usv)) return worst;
        }
      } else if (!need(world_.start, r + keep_off_usv + cfg_.start_jitter)) {
        return worst;
      }
      for (size_t o = 0; o < i; ++o) {
        if (!need(world_.obstacles[o].pos, r + world_.obstacles[o].radius)) return worst;
      }
      return worst;
    };
    auto draw = [&] {
      return Vec2{rng_.Uniform(-hw + margin, hw - margin), rng_.Uniform(-hw + margin, hw - margin)};
    };
    bool placed = false;
    for (int attempt = 0; attempt < kPlacementTries && !placed; ++attempt) {
      ob.pos = draw();
      placed = clearance(ob.pos, /*any_miss=*/true) >= 0.0f;
    }
    // Crowded: keep the clearest of a few more draws rather than the last one.
    float best = -INFINITY;
    for (int attempt = 0; attempt < kPlacementTries / 8 && !placed; ++attempt) {
      const Vec2 c = draw();
      const float cl = clearance(c, /*any_miss=*/false);
      if (cl > best) {
        best = cl;
        ob.pos = c;
      }
    }
    const float heading = rng_.Uniform(0.0f, 6.2831853f);
    ob.vel = {cfg_.drift_speed * std::cos(heading), cfg_.drift_speed * std::sin(heading)};
  }
}

void Env::Reset(float* obs) {
  const Region& s = cfg_.start_region;
  world_.start =
      s.set ? Vec2{rng_.Uniform(s.min.x, s.max.x), rng_.Uniform(s.min.y, s.max.y)} : cfg_.start;
  if (cfg_.random_targets) PlaceTargets();
  if (cfg_.obstacle_region.set) PlaceStaticObstacles();
  PlaceUsvs();
  PlaceDynamicObstacles(/*avoid_usvs=*/false);
  for (Vec2& v : world_.vel) v = {};
  world_.step = 0;
  metrics_.Clear();
  info_ = StepInfo();
  UpdateAssignmentAndGraph(FixedCount<0>{}, /*fresh=*/true);
  ChooseFrame();
  Observe(obs);
}

void Env::ChooseFrame() {
  frame_ = SquareFrame();
  if (!cfg_.canonical_frame) return;
  Vec2 centroid;
  for (const Vec2& t : world_.targets) centroid += t;
  centroid = (1.0f / static_cast<float>(world_.targets.size())) * centroid;
  frame_ = SquareFrame::Facing(centroid - world_.start);
}

void Env::Observe(float* obs) {
  if (!cfg_.canonical_frame) {
    obs_.Write(world_, obs);
    return;
  }
  // The assignment and the links depend on distances only, which the frame keeps.
  const WorldState& w = world_;
  WorldState& f = framed_;
  f.pos.resize(w.pos.size());
  f.vel.resize(w.vel.size());
  f.targets.resize(w.targets.size());
  f.obstacles = w.obstacles;
  for (size_t i = 0; i < w.pos.size(); ++i) {
    f.pos[i] = frame_.ToFrame(w.pos[i]);
    f.vel[i] = frame_.ToFrame(w.vel[i]);
  }
  for (size_t t = 0; t < w.targets.size(); ++t) f.targets[t] = frame_.ToFrame(w.targets[t]);
  for (Obstacle& o : f.obstacles) {
    o.pos = frame_.ToFrame(o.pos);
    o.vel = frame_.ToFrame(o.vel);
  }
  f.assigned = w.assigned;
  f.graph = w.graph;
  f.step = w.step;
  f.start = frame_.ToFrame(w.start);
  obs_.Write(f, obs);
}

void Env::ResetTo(const std::vector<Vec2>& usv_pos, const std::vector<Vec2>& targets, float* obs) {
  Reset(obs);
  std::copy_n(usv_pos.begin(), std::min<size_t>(usv_pos.size(), world_.pos.size()),
              world_.pos.begin());
  if (cfg_.random_targets) {
    std::copy_n(targets.begin(), std::min(targets.size(), world_.targets.size()),
                world_.targets.begin());
  }
  UpdateAssignmentAndGraph(FixedCount<0>{}, /*fresh=*/true);
  ChooseFrame();
  Observe(obs);
}

template <class N>
void Env::ApplyForces(N fixed, const float* actions) {
  const int k = Count(fixed, cfg_.num_usvs);
  // action_base: APF: the actions are corrections to APF's, planned on this step's world.
  if (cfg_.residual_apf) ApfActions(cfg_, world_, frame_, ApfParams(), base_.data());
  for (int i = 0; i < k; ++i) {
    Vec2 a{Clip(actions[2 * i]), Clip(actions[2 * i + 1])};
    if (cfg_.residual_apf) {
      // APF's action is in the box already; the sum is scaled back into it as APF's own is.
      a = ScaleIntoActionBox(Vec2{base_[2 * i], base_[2 * i + 1]} + cfg_.residual_scale * a);
    }
    Vec2 world_a = cfg_.canonical_frame ? frame_.ToWorld(a) : a;
    if (cfg_.obstacle_shield) world_a = ShieldFromObstacles(cfg_, world_, ApfParams(), i, world_a);
    force_[i] = cfg_.force_scale * world_a;
  }
  if (cfg_.contact_force <= 0.0f) return;
  // MPE's soft contact: f = c * (pa - pb)/|pa - pb| * logaddexp(0, -(d - dmin)/k) * k.
  const float margin = cfg_.contact_margin;
  auto contact = [&](Vec2 delta, float dmin, Vec2* on_a, Vec2* on_b) {
    // Most pairs are far apart: rule them out on the squared distance, with a margin so
    // that only pairs the exact test below would skip too are skipped here.
    const float far = (dmin - kNegligibleContact * margin) * 1.001f;
    if (Norm2(delta) > far * far) return;
    const float d = Norm(delta);
    const float x = -(d - dmin) / margin;
    if (x < kNegligibleContact || d <= 0.0f) return;
    const float penetration = (std::max(x, 0.0f) + std::log1p(std::exp(-std::fabs(x)))) * margin;
    const Vec2 f = (cfg_.contact_force * penetration / d) * delta;
    *on_a += f;
    if (on_b != nullptr) *on_b += -1.0f * f;
  };
  for (int i = 0; i < k; ++i) {
    for (int j = i + 1; j < k; ++j) {
      contact(world_.pos[i] - world_.pos[j], 2.0f * cfg_.usv_size, &force_[i], &force_[j]);
    }
    for (const Obstacle& o : world_.obstacles) {
      contact(world_.pos[i] - o.pos, cfg_.usv_size + o.radius, &force_[i], nullptr);
    }
  }
}

void Env::MoveObstacles() {
  const float hw = cfg_.arena_half_width;
  if (cfg_.drift_speed > 0.0f) {
    for (Obstacle& ob : world_.obstacles) {
      if (!ob.dynamic) continue;
      ob.pos += cfg_.dt * ob.vel;
      // Bounce: reflect the velocity and the overshoot at the arena edge.
      const float lim = std::max(0.0f, hw - ob.radius);
      if (ob.pos.x > lim || ob.pos.x < -lim) {
        ob.vel.x = -ob.vel.x;
        ob.pos.x = std::clamp(ob.pos.x > 0 ? 2 * lim - ob.pos.x : -2 * lim - ob.pos.x, -lim, lim);
      }
      if (ob.pos.y > lim || ob.pos.y < -lim) {
        ob.vel.y = -ob.vel.y;
        ob.pos.y = std::clamp(ob.pos.y > 0 ? 2 * lim - ob.pos.y : -2 * lim - ob.pos.y, -lim, lim);
      }
    }
  }
  if (cfg_.relocate_every > 0 && cfg_.num_dynamic_obstacles > 0 &&
      world_.step % cfg_.relocate_every == 0) {
    PlaceDynamicObstacles(/*avoid_usvs=*/true);
  }
}

template <class N>
void Env::UpdateAssignmentAndGraph(N fixed, bool fresh) {
  const int k = Count(fixed, cfg_.num_usvs);
  if (cfg_.kind == ScenarioConfig::Kind::kMpeSimpleSpread || k == 1) {
    for (int i = 0; i < k; ++i) world_.assigned[i] = i;
  } else {
    for (int i = 0; i < k; ++i) {
      for (int t = 0; t < k; ++t) cost_[i * k + t] = Distance(world_.pos[i], world_.targets[t]);
    }
    if (fresh || cfg_.reassign_margin <= 0.0f) {
      Assignment::Solve(cost_.data(), k, world_.assigned.data());
    } else {
      const float shortest = Assignment::Solve(cost_.data(), k, matching_.data());
      float current = 0.0f;
      for (int i = 0; i < k; ++i) current += cost_[i * k + world_.assigned[i]];
      if (current - shortest > cfg_.reassign_margin) {
        std::copy_n(matching_.begin(), k, world_.assigned.begin());
      }
    }
  }
  world_.graph.Build(world_.pos.data(), k, cfg_.rho_c);
}

StepResult Env::Step(const float* actions, float* obs, float* rewards) {
  return WithFixedCount(cfg_.num_usvs,
                        [&](auto fixed) { return StepFixed(fixed, actions, obs, rewards); });
}

template <class N>
StepResult Env::StepFixed(N fixed, const float* actions, float* obs, float* rewards) {
  const int k = Count(fixed, cfg_.num_usvs);
  ApplyForces(fixed, actions);
  const float keep = 1.0f - cfg_.damping;
  const float accel = cfg_.dt / cfg_.usv_mass;
  const float cap2 = cfg_.max_speed * cfg_.max_speed;
  for (int i = 0; i < k; ++i) {
    Vec2& p = world_.pos[i];
    Vec2& v = world_.vel[i];
    p += cfg_.dt * v;
    metrics_.path_length[i] += cfg_.dt * Norm(v);
    v = keep * v + accel * force_[i];
    if (cfg_.max_speed > 0.0f) {
      const float s2 = Norm2(v);
      if (s2 > cap2) v = (cfg_.max_speed / std::sqrt(s2)) * v;
    }
  }
  ++world_.step;
  if (cfg_.num_dynamic_obstacles > 0) MoveObstacles();
  UpdateAssignmentAndGraph(fixed, /*fresh=*/false);

  info_.usv_collisions = info_.obstacle_collisions = info_.threat_intrusions = 0;
  info_.obstacle_threat_intrusions = 0;
  info_.out_of_arena = 0;
  ComputeRewards(cfg_, world_, &info_, rewards);
  info_.connected = world_.graph.connected();

  // Success: every target area holds a USV and every USV sits in a target area; with
  // non-overlapping targets that makes the USVs distinct.
  const float ts2 = cfg_.target_size * cfg_.target_size;
  uint32_t covered = 0;
  int inside = 0;
  for (int i = 0; i < k; ++i) {
    bool in_any = false;
    for (int t = 0; t < k; ++t) {
      if (Norm2(world_.pos[i] - world_.targets[t]) <= ts2) {
        covered |= 1u << t;
        in_any = true;
      }
    }
    inside += in_any ? 1 : 0;
  }
  const uint32_t all_targets = k >= 32 ? 0xFFFFFFFFu : (1u << k) - 1u;
  bool success = inside == k && covered == all_targets;
  if (success && cfg_.targets_may_overlap()) {
    for (int i = 0; i < k; ++i) {
      for (int t = 0; t < k; ++t) {
        cost_[i * k + t] = Norm2(world_.pos[i] - world_.targets[t]) <= ts2 ? 0.0f : 1.0f;
      }
    }
    int match[kMaxUsvs];
    success = Assignment::Solve(cost_.data(), k, match) == 0.0f;
  }
  info_.success = success;

  metrics_.steps = world_.step;
  metrics_.usv_collisions += info_.usv_collisions;
  metrics_.obstacle_collisions += info_.obstacle_collisions;
  metrics_.threat_intrusions += info_.threat_intrusions;
  metrics_.obstacle_threat_intrusions += info_.obstacle_threat_intrusions;
  metrics_.out_of_arena_steps += info_.out_of_arena;
  metrics_.disconnected_steps += info_.connected ? 0 : 1;
  if (success && metrics_.steps_to_success < 0) metrics_.steps_to_success = world_.step;
  for (int i = 0; i < k; ++i) {
    metrics_.usv_return[i] += rewards[i];
    for (int c = 0; c < kNumRewardComponents; ++c) {
      metrics_.component_return[c] += info_.components[i][c];
    }
  }

  StepResult result;
  result.terminal = cfg_.end_on_success && success;
  result.truncated = !result.terminal && world_.step >= cfg_.max_steps;
  // An episode succeeds when it ends with the targets taken (or ended because of it).
  if (result.done()) metrics_.success = success;
  Observe(obs);
  return result;
}

}  // namespace flotilla::sim
