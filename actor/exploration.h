#pragma once

#include <cstdint>

#include "common/experiment.h"
#include "common/rng.h"

namespace flotilla::actor {

// Turns policy actions into exploring ones: uniform in [-1, 1] during warm-up, then the
// policy's action plus decaying Gaussian noise, clipped to [-1, 1]. Seeded per actor.
class Exploration {
 public:
  Exploration(const ExplorationSettings& cfg, uint64_t seed);

  bool warming_up(int64_t env_step) const { return env_step < cfg_.warmup_steps; }
  float sigma(int64_t env_step) const;
  // actions[n]: policy output in, exploring action out. During warm-up the input is ignored.
  void Apply(int64_t env_step, float* actions, int n);

 private:
  ExplorationSettings cfg_;
  Rng rng_;
};

}  // namespace flotilla::actor
