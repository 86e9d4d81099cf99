#pragma once

#include <cstdint>

#include "common/rng.h"
#include "common/rng_streams.h"
#include "sim/env.h"

namespace flotilla::sim {

// Chooses all K USVs' actions for one env. Classical controllers read the world state;
// learned policies read the observations.
class Controller {
 public:
  virtual ~Controller() = default;
  // Called at the start of every episode.
  virtual void Reset() {}
  // obs: K * env.obs_dim(); actions: K * 2 values in [-1, 1].
  virtual void Act(const Env& env, const float* obs, float* actions) = 0;
};

// Uniform random actions in [-1, 1] from its own RNG (the env's stream is untouched, so
// every controller sees the same episodes for the same seed).
class RandomController : public Controller {
 public:
  explicit RandomController(uint64_t seed) : rng_(seed, rng_stream::kRandomController) {}
  void Act(const Env& env, const float* obs, float* actions) override;

 private:
  Rng rng_;
};

}  // namespace flotilla::sim
