#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/env_spec.h"

namespace flotilla {

// One layer of an actor, W row-major rows x cols (rows = outputs). kDense layers form an MLP,
// y = act(W x + b). A set-based actor starts with a small program instead (sim/observation.h
// SLOTS gives the observation's parts; policy/policy_runtime.h runs it):
//   kSelf      s = relu(W x[offset, offset + cols) + b), the USV's own features;
//   kEntities  e_j = relu(W x_j + b) for the `count` entities x_j = x[offset + j cols, + cols),
//              whose last feature is the mask (1 = present);
//   kQuery     right after its kEntities: q = W s + b, then the attention pool
//              sum_j softmax_j(q . e_j / sqrt(rows)) e_j over the present entities (0 if none).
// The first kDense layer reads [s, pool_1, pool_2, ...]; the layers run in this order.
struct DenseLayer {
  enum Kind : uint32_t { kDense = 0, kSelf = 1, kEntities = 2, kQuery = 3 };
  uint32_t rows = 0;
  uint32_t cols = 0;
  std::vector<float> weight;
  std::vector<float> bias;
  uint32_t kind = kDense;
  uint32_t offset = 0;  // kSelf, kEntities: first observation feature read
  uint32_t count = 0;   // kEntities: entities of cols features each
};

// Where the entities of each kind sit in an observation row (SLOTS: other targets, obstacles,
// other USVs), for set-based actors. Empty for observations without that structure.
struct EntityLayout {
  struct Group {
    uint32_t offset = 0;  // first feature of entity 0
    uint32_t count = 0;   // entity slots
    uint32_t width = 0;   // features per entity, the last of them the mask
    bool operator==(const Group& o) const {
      return offset == o.offset && count == o.count && width == o.width;
    }
  };
  uint32_t self_dim = 0;  // features [0, self_dim) describe the USV itself
  std::vector<Group> groups;

  bool empty() const { return groups.empty(); }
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
  // policy.attention: the width of a set-based actor's embeddings over `entities`; 0 = MLP.
  uint32_t attention = 0;
  EntityLayout entities{};

  uint32_t networks() const { return shared ? 1u : static_cast<uint32_t>(env.num_agents); }
};

}  // namespace flotilla
