#include "sim/apf.h"

#include <algorithm>
#include <cmath>

namespace flotilla::sim {
namespace {

// Caps the desired closing speed on a body at `away` (from it to us, length dist) moving at
// body_vel, whose kept-clear radius is `clear`; blocked speed is partly turned sideways.
void Repel(Vec2 away, float dist, Vec2 body_vel, float clear, float brake, const ApfParams& p,
           Vec2 to_target, Vec2* desired) {
  const Vec2 n = (1.0f / dist) * away;
  const float gap = dist - clear;
  const float inward = -Dot(*desired - body_vel, n);
  const float allowed = std::sqrt(2.0f * brake * std::max(gap, 0.0f));
  if (inward > allowed) {
    const float excess = inward - allowed;
    *desired += excess * n;
    Vec2 t{-n.y, n.x};
    if (Dot(t, to_target) < 0.0f) t = -1.0f * t;
    *desired += (excess * p.swirl) * t;
  }
  if (gap < 0.0f) *desired += (-gap * p.push_out) * n;
}

// The obstacle caps on USV i's desired velocity. Two passes: a USV squeezed between two
// obstacles needs both caps to hold at once.
void CapAtObstacles(const ScenarioConfig& cfg, const WorldState& w, const ApfParams& p, int i,
                    float brake, Vec2 to_target, Vec2* desired) {
  for (int pass = 0; pass < 2; ++pass) {
    for (const Obstacle& o : w.obstacles) {
      const Vec2 away = w.pos[i] - o.pos;
      const float dist = std::max(Norm(away), 1e-6f);
      Repel(away, dist, o.vel, o.radius + cfg.usv_size + p.obstacle_margin * cfg.sigma, brake, p,
            to_target, desired);
    }
  }
}

float Brake(const ScenarioConfig& cfg, const ApfParams& p) {
  return p.brake_share * cfg.force_scale / cfg.usv_mass;
}

// The action (before the action box) whose step takes USV i from its velocity to `desired`:
// v' = (1 - damping) v + (force_scale dt / m) a, solved for a.
Vec2 ActionReaching(const ScenarioConfig& cfg, const WorldState& w, int i, Vec2 desired) {
  const float gain = cfg.usv_mass / (cfg.force_scale * cfg.dt);
  return gain * (desired - (1.0f - cfg.damping) * w.vel[i]);
}

}  // namespace

void ApfActions(const ScenarioConfig& cfg, const WorldState& w, const SquareFrame& frame,
                const ApfParams& params, float* actions) {
  const int k = w.num_usvs();
  const float brake = Brake(cfg, params);
  for (int i = 0; i < k; ++i) {
    const Vec2 p = w.pos[i];
    const Vec2 to_target = w.targets[w.assigned[i]] - p;
    const float d = Norm(to_target);
    Vec2 desired;
    if (d > 1e-6f) {
      desired = (params.cruise_speed * std::min(1.0f, d / params.slow_radius) / d) * to_target;
    }
    // Pull toward the nearest fleet-mate when even that link is about to break.
    int nearest = -1;
    float nearest_d = INFINITY;
    for (int j = 0; j < k; ++j) {
      const float dj = Distance(p, w.pos[j]);
      if (j != i && dj < nearest_d) {
        nearest_d = dj;
        nearest = j;
      }
    }
    const float link_limit = params.link_fraction * cfg.rho_c;
    if (nearest >= 0 && nearest_d > link_limit) {
      const float pull = params.link_gain * (nearest_d - link_limit) / (cfg.rho_c - link_limit);
      desired += (pull / nearest_d) * (w.pos[nearest] - p);
    }
    // USVs first, so the obstacle caps (which keep the hard constraints) have the last word.
    for (int j = 0; j < k; ++j) {
      if (j == i) continue;
      const Vec2 away = p - w.pos[j];
      const float dist = std::max(Norm(away), 1e-6f);
      Repel(away, dist, Vec2{}, 2.0f * cfg.usv_size + params.usv_margin * cfg.sigma, brake, params,
            to_target, &desired);
    }
    CapAtObstacles(cfg, w, params, i, brake, to_target, &desired);
    const float speed = Norm(desired);
    const float limit = cfg.max_speed > 0.0f ? cfg.max_speed : 2.0f * params.cruise_speed;
    if (speed > limit) desired = (limit / speed) * desired;
    const Vec2 a = ScaleIntoActionBox(ActionReaching(cfg, w, i, desired));
    // The env takes actions in its episode's frame (canonical_frame); APF plans in the world's.
    const Vec2 f = frame.ToFrame(a);
    actions[2 * i] = f.x;
    actions[2 * i + 1] = f.y;
  }
}

Vec2 ShieldFromObstacles(const ScenarioConfig& cfg, const WorldState& w, const ApfParams& p, int i,
                         Vec2 a) {
  // The velocity a reaches this step, as the env steps it.
  const Vec2 reached =
      (1.0f - cfg.damping) * w.vel[i] + (cfg.force_scale * cfg.dt / cfg.usv_mass) * a;
  Vec2 desired = reached;
  CapAtObstacles(cfg, w, p, i, Brake(cfg, p), w.targets[w.assigned[i]] - w.pos[i], &desired);
  if (desired.x == reached.x && desired.y == reached.y) return a;
  return ScaleIntoActionBox(ActionReaching(cfg, w, i, desired));
}

}  // namespace flotilla::sim
