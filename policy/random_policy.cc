#include "policy/random_policy.h"

#include <cmath>

#include "common/rng.h"
#include "common/rng_streams.h"

namespace flotilla::policy {

PolicyParams RandomPolicy(const PolicyShape& shape, uint64_t seed) {
  PolicyParams p;
  p.obs_dim = static_cast<uint32_t>(shape.env.obs_dim);
  p.action_dim = static_cast<uint32_t>(shape.env.action_dim);
  Rng rng(seed, rng_stream::kRandomPolicy);
  p.agents.resize(shape.networks());
  for (auto& layers : p.agents) {
    uint32_t in = static_cast<uint32_t>(shape.env.obs_dim);
    for (size_t l = 0; l <= shape.hidden.size(); ++l) {
      const uint32_t out =
          l < shape.hidden.size() ? shape.hidden[l] : static_cast<uint32_t>(shape.env.action_dim);
      DenseLayer d;
      d.rows = out;
      d.cols = in;
      const float limit = std::sqrt(6.0f / static_cast<float>(in + out));
      d.weight.resize(static_cast<size_t>(out) * in);
      for (float& x : d.weight) x = rng.Uniform(-limit, limit);
      d.bias.assign(out, 0.0f);
      layers.push_back(std::move(d));
      in = out;
    }
  }
  return p;
}

}  // namespace flotilla::policy
