#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/env_spec.h"

namespace flotilla {

// One dense layer, y = act(W x + b), W row-major rows x cols (rows = outputs).
struct DenseLayer {
  uint32_t rows = 0;
  uint32_t cols = 0;
  std::vector<float> weight;
  std::vector<float> bias;
};

// The decentralised actor networks of all K agents as plain arrays. A value type that both
// the transport (common/dds/weights_codec.h) and the policy runtime (policy/) use, so it
// lives in the base: neither side may include the other.
struct PolicyParams {
  uint32_t obs_dim = 0;
  uint32_t action_dim = 0;
  std::string hidden_activation = "relu";
  std::string output_activation = "tanh";
  std::vector<std::vector<DenseLayer>> agents;  // [agent][layer]
};

// The layer widths a run expects: obs_dim -> hidden... -> action_dim for each of K agents,
// or for the one network all K share.
struct PolicyShape {
  EnvSpec env;
  std::vector<uint32_t> hidden;
  bool shared = false;  // one actor network for every agent (policy.shared)

  uint32_t networks() const { return shared ? 1u : static_cast<uint32_t>(env.num_agents); }
};

}  // namespace flotilla
