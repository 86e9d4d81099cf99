#pragma once

#include <algorithm>
#include <cmath>

#include "sim/scenario.h"
#include "sim/square_frame.h"
#include "sim/world_state.h"

namespace flotilla::sim {

// Gains of the potential field (speeds in m/s, distances in m).
struct ApfParams {
  float cruise_speed = 0.6f;  // desired speed far from the target
  float slow_radius = 0.25f;  // distance to the target over which the speed ramps down
  // Obstacles and other USVs repel: the speed toward one is capped so the USV can still
  // brake before the gap closes (gap measured to the critical area edge times this share).
  float obstacle_margin = 0.6f;  // share of sigma kept clear around obstacles
  float usv_margin = 1.0f;       // share of sigma kept clear between USVs
  float brake_share = 0.3f;      // share of the maximum deceleration the cap relies on
  float swirl = 0.5f;            // blocked speed turned sideways, toward the target's side
  float push_out = 5.0f;         // m/s per m of intrusion into the kept-clear zone
  float link_fraction = 0.8f;    // a nearest fleet-mate farther than this share of rho_c pulls
  float link_gain = 1.5f;        // pull, m/s at rho_c
};

// a scaled (not clipped per axis) into the action box [-1, 1]^2, so the force keeps its direction.
inline Vec2 ScaleIntoActionBox(Vec2 a) {
  return (1.0f / std::max({std::fabs(a.x), std::fabs(a.y), 1.0f})) * a;
}

// The classical baseline's actions for the world w of scenario cfg: Hungarian assignment (the
// env's matching, w.assigned), attraction to the matched target, repulsion from obstacles
// (with a tangential part to slide around them) and from close USVs, and a pull back toward
// the nearest fleet-mate when that link nears rho_c. The desired velocity is reached by a
// one-step inversion of the dynamics, scaled into the action box. actions: K * 2 values, in
// `frame` (the env's episode frame). Allocates nothing, so an Env step can call it.
void ApfActions(const ScenarioConfig& cfg, const WorldState& w, const SquareFrame& frame,
                const ApfParams& p, float* actions);

// USV i's action a (in the world's frame) through APF's obstacle caps (obstacle_shield): the
// velocity a would reach this step is capped as APF caps its own desired velocity, and the
// action that reaches the capped one comes back, scaled into the action box; an action that
// keeps clear of every obstacle comes back unchanged.
Vec2 ShieldFromObstacles(const ScenarioConfig& cfg, const WorldState& w, const ApfParams& p, int i,
                         Vec2 a);

}  // namespace flotilla::sim
