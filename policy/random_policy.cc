#include "policy/random_policy.h"

#include <cmath>

#include "common/policy_structure.h"
#include "common/rng.h"
#include "common/rng_streams.h"

namespace flotilla::policy {

PolicyParams RandomPolicy(const PolicyShape& shape, uint64_t seed) {
  PolicyParams p;
  p.obs_dim = static_cast<uint32_t>(shape.env.obs_dim);
  p.action_dim = static_cast<uint32_t>(shape.env.action_dim);
  Rng rng(seed, rng_stream::kRandomPolicy);
  p.agents.assign(shape.networks(), LayerShapes(shape));
  for (auto& layers : p.agents) {
    for (DenseLayer& d : layers) {
      const float limit = std::sqrt(6.0f / static_cast<float>(d.cols + d.rows));
      d.weight.resize(static_cast<size_t>(d.rows) * d.cols);
      for (float& x : d.weight) x = rng.Uniform(-limit, limit);
      d.bias.assign(d.rows, 0.0f);
    }
  }
  return p;
}

}  // namespace flotilla::policy
