#pragma once

#include <cstdint>

#include "common/rng.h"

namespace flotilla::actor {

struct ExplorationConfig {
  int64_t warmup_steps =
      0;  // env steps of uniform random actions (the paper: until replay is full)
  float sigma_start = 0.3f;      // Gaussian noise std after warm-up, in action units
  float sigma_end = 0.05f;       // floor reached after decay_steps
  int64_t decay_steps = 100000;  // env steps over which sigma decays linearly
};

// Turns policy actions into exploring ones: uniform in [-1, 1] during warm-up, then the
// policy's action plus decaying Gaussian noise, clipped to [-1, 1]. Seeded per actor.
class Exploration {
 public:
  Exploration(const ExplorationConfig& cfg, uint64_t seed);

  bool warming_up(int64_t env_step) const { return env_step < cfg_.warmup_steps; }
  float sigma(int64_t env_step) const;
  // actions[n]: policy output in, exploring action out. During warm-up the input is ignored.
  void Apply(int64_t env_step, float* actions, int n);

 private:
  ExplorationConfig cfg_;
  Rng rng_;
};

}  // namespace flotilla::actor
