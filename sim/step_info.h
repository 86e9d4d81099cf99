#pragma once

#include <array>

#include "sim/scenario.h"

namespace flotilla::sim {

// Reward components of eq. (6)-(11), reported separately per USV. For the MPE scenario
// kDistance holds the global (landmark coverage) term and kCollision the local one.
enum RewardComponent { kLeave = 0, kCollision = 1, kThreat = 2, kDistance = 3 };
inline constexpr int kNumRewardComponents = 4;
inline constexpr const char* kRewardComponentNames[kNumRewardComponents] = {"leave", "collision",
                                                                            "threat", "distance"};

// What happened in one step, beyond observations and rewards.
struct StepInfo {
  // Signed contribution of each component to each USV's individual reward.
  std::array<std::array<float, kNumRewardComponents>, kMaxUsvs> components{};
  int usv_collisions = 0;              // USV pairs in contact
  int obstacle_collisions = 0;         // USV-obstacle pairs in contact
  int threat_intrusions = 0;           // pairs inside a critical area but not in contact
  int obstacle_threat_intrusions = 0;  // of those, USV-obstacle pairs
  int out_of_arena = 0;                // USVs outside the arena
  bool connected = true;               // the communication graph is connected
  bool success = false;                // every target area holds a distinct USV
};

// Totals over one episode (the figures the paper reports, and more).
struct EpisodeMetrics {
  bool success = false;
  int steps = 0;
  int steps_to_success = -1;  // first step with success, -1 if never
  int usv_collisions = 0;     // summed over steps (pair-steps in contact)
  int obstacle_collisions = 0;
  int threat_intrusions = 0;
  int obstacle_threat_intrusions = 0;
  int disconnected_steps = 0;
  int out_of_arena_steps = 0;                 // USV-steps outside the arena
  std::array<float, kMaxUsvs> path_length{};  // m, per USV
  std::array<float, kMaxUsvs> usv_return{};   // undiscounted, per USV (as rewarded)
  std::array<float, kNumRewardComponents> component_return{};  // summed over USVs

  void Clear() { *this = EpisodeMetrics(); }
};

}  // namespace flotilla::sim
