#include "sim/reward.h"

#include <cmath>

#include "sim/fixed_count.h"

namespace flotilla::sim {
namespace {

template <class N>
void UsvNavigationRewards(N fixed, const ScenarioConfig& cfg, const WorldState& w, StepInfo* info,
                          float* rewards) {
  const int k = Count(fixed, w.num_usvs());
  const RewardConfig& rc = cfg.reward;
  const float usv_contact = 2.0f * cfg.usv_size;
  for (int i = 0; i < k; ++i) info->components[i] = {};
  for (int i = 0; i < k; ++i) {
    auto& comp = info->components[i];
    const Vec2 p = w.pos[i];
    const bool outside =
        std::fabs(p.x) > cfg.arena_half_width || std::fabs(p.y) > cfg.arena_half_width;
    info->out_of_arena += outside ? 1 : 0;
    const bool cut_off = k > 1 && !w.graph.InLargest(i);
    if (outside || cut_off) comp[kLeave] -= rc.leave_penalty;

    for (int j = i + 1; j < k; ++j) {
      const float d = Distance(p, w.pos[j]);
      if (d < usv_contact) {
        ++info->usv_collisions;
        comp[kCollision] -= rc.collision_penalty;
        info->components[j][kCollision] -= rc.collision_penalty;
      } else if (const float f = ThreatFraction(d, usv_contact, cfg.sigma); f > 0.0f) {
        ++info->threat_intrusions;
        comp[kThreat] -= rc.threat_penalty * f;
        info->components[j][kThreat] -= rc.threat_penalty * f;
      }
    }
    const float d_target = Distance(p, w.targets[w.assigned[i]]);
    const bool threat_counts = rc.obstacle_threat_in_target || d_target > cfg.target_size;
    for (const Obstacle& o : w.obstacles) {
      const float d = Distance(p, o.pos);
      const float contact = o.radius + cfg.usv_size;
      if (d < contact) {
        ++info->obstacle_collisions;
        comp[kCollision] -= rc.collision_penalty;
      } else if (const float f = ThreatFraction(d, contact, cfg.sigma); f > 0.0f) {
        ++info->threat_intrusions;
        ++info->obstacle_threat_intrusions;
        if (threat_counts) comp[kThreat] -= rc.threat_penalty * f;
      }
    }
    comp[kDistance] += rc.k_dis / std::max(d_target, rc.distance_floor);
  }
  float team = 0.0f;
  for (int i = 0; i < k; ++i) {
    const auto& comp = info->components[i];
    rewards[i] = comp[kLeave] + comp[kCollision] + comp[kThreat] + comp[kDistance];
    team += rewards[i];
  }
  if (rc.shared) {
    for (int i = 0; i < k; ++i) rewards[i] = team;
  }
}

// MPE2 simple_spread: global = -sum over landmarks of the closest agent's distance,
// local = -1 per other agent in contact; reward = global*(1-ratio) + local*ratio.
template <class N>
void MpeRewards(N fixed, const ScenarioConfig& cfg, const WorldState& w, StepInfo* info,
                float* rewards) {
  const int k = Count(fixed, w.num_usvs());
  float global = 0.0f;
  for (int l = 0; l < k; ++l) {  // K landmarks
    const Vec2 t = w.targets[l];
    // One square root per landmark: sqrt is monotonic and correctly rounded, so the root
    // of the smallest squared distance is the smallest distance, to the bit.
    float best2 = INFINITY;
    for (int i = 0; i < k; ++i) best2 = std::min(best2, Norm2(w.pos[i] - t));
    global -= std::sqrt(best2);
  }
  const float contact2 = 4.0f * cfg.usv_size * cfg.usv_size;
  const float ratio = cfg.reward.local_ratio;
  int contacts[kMaxUsvs] = {};
  for (int i = 0; i < k; ++i) {
    for (int j = i + 1; j < k; ++j) {
      if (Norm2(w.pos[i] - w.pos[j]) < contact2) {
        ++contacts[i];
        ++contacts[j];
        ++info->usv_collisions;
      }
    }
  }
  for (int i = 0; i < k; ++i) {
    auto& comp = info->components[i];
    comp = {};
    comp[kDistance] = global * (1.0f - ratio);
    comp[kCollision] = -static_cast<float>(contacts[i]) * ratio;
    rewards[i] = comp[kDistance] + comp[kCollision];
  }
}

}  // namespace

void ComputeRewards(const ScenarioConfig& cfg, const WorldState& world, StepInfo* info,
                    float* rewards) {
  WithFixedCount(world.num_usvs(), [&](auto fixed) {
    if (cfg.kind == ScenarioConfig::Kind::kMpeSimpleSpread) {
      MpeRewards(fixed, cfg, world, info, rewards);
    } else {
      UsvNavigationRewards(fixed, cfg, world, info, rewards);
    }
  });
}

}  // namespace flotilla::sim
