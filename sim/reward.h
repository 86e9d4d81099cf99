#pragma once

#include "sim/scenario.h"
#include "sim/step_info.h"
#include "sim/world_state.h"

namespace flotilla::sim {

// Computes one step's rewards from the world after the move: eq. (6)-(11) for USV
// navigation, MPE's simple_spread reward for that scenario. Writes rewards[K] (the team sum
// for each USV when reward.shared) and the components and event counts in *info.
void ComputeRewards(const ScenarioConfig& cfg, const WorldState& world, StepInfo* info,
                    float* rewards);

// Eq. (9): critical-area penalty fraction for a pair at distance d whose contact distance is
// `contact` (0 outside contact + sigma, rising linearly to 1 at contact).
inline float ThreatFraction(float d, float contact, float sigma) {
  if (sigma <= 0.0f || d >= contact + sigma || d < contact) return 0.0f;
  return (contact + sigma - d) / sigma;
}

}  // namespace flotilla::sim
