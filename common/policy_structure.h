#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/policy_params.h"

namespace flotilla {

// The layers a run's actor has (common/policy_params.h), sizes and kinds only (no weights):
// an MLP obs_dim -> hidden... -> action_dim, or with shape.attention > 0 the set program over
// shape.entities followed by the MLP head on its pooled features.
std::vector<DenseLayer> LayerShapes(const PolicyShape& shape);

// What is wrong with `layers` as one actor network on obs_dim inputs with action_dim outputs
// (kinds out of order, sizes that do not chain, a slice past the observation, weight counts,
// non-finite values); "" when the runtime can run it.
std::string LayerProblem(const std::vector<DenseLayer>& layers, uint32_t obs_dim,
                         uint32_t action_dim);

// Whether the network starts with the set program (kSelf).
inline bool IsSetNetwork(const std::vector<DenseLayer>& layers) {
  return !layers.empty() && layers[0].kind == DenseLayer::kSelf;
}

}  // namespace flotilla
