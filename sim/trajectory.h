#pragma once

#include <cstdint>
#include <vector>

#include "sim/controller.h"
#include "sim/env.h"
#include "sim/scenario.h"
#include "sim/world_state.h"

namespace flotilla::sim {

// One recorded episode: the world after reset and after every step, and what happened.
struct Trajectory {
  std::vector<WorldState> frames;        // frames[0] is the reset state
  std::vector<int> usv_collision_steps;  // step index of every frame with a USV contact
  std::vector<int> obstacle_collision_steps;
  bool success = false;

  // Appends env's current state: the reset state first, then the state after each step
  // with that step's contacts.
  void Add(const Env& env);
};

// Runs the first episode of env (seed, 0) under `controller`, keeping every frame.
Trajectory RecordEpisode(const ScenarioConfig& cfg, Controller& controller, uint64_t seed);

}  // namespace flotilla::sim
