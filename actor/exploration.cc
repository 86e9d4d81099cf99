#include "actor/exploration.h"

#include <algorithm>
#include <stdexcept>

#include "common/rng_streams.h"

namespace flotilla::actor {

Exploration::Exploration(const ExplorationSettings& cfg, uint64_t seed)
    : cfg_(cfg), rng_(seed, rng_stream::kExploration) {
  if (cfg.warmup_steps < 0 || cfg.sigma_decay_steps < 0 || !(cfg.sigma_start >= 0) ||
      !(cfg.sigma_end >= 0)) {
    throw std::invalid_argument("Exploration: steps and sigmas must be >= 0");
  }
}

float Exploration::sigma(int64_t env_step) const {
  const int64_t since = std::max<int64_t>(0, env_step - cfg_.warmup_steps);
  if (cfg_.sigma_decay_steps == 0 || since >= cfg_.sigma_decay_steps) return cfg_.sigma_end;
  const float f = static_cast<float>(since) / static_cast<float>(cfg_.sigma_decay_steps);
  return cfg_.sigma_start + f * (cfg_.sigma_end - cfg_.sigma_start);
}

void Exploration::Apply(int64_t env_step, float* actions, int n) {
  if (warming_up(env_step)) {
    for (int i = 0; i < n; ++i) actions[i] = rng_.Uniform(-1.0f, 1.0f);
    return;
  }
  const float s = sigma(env_step);
  if (s <= 0.0f) return;
  for (int i = 0; i < n; ++i) actions[i] = std::clamp(actions[i] + s * rng_.Normal(), -1.0f, 1.0f);
}

}  // namespace flotilla::actor
