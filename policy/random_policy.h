#pragma once

#include <cstdint>

#include "common/policy_params.h"

namespace flotilla::policy {

// Random parameters of the given shape (Glorot-uniform weights, zero biases), seeded: the
// learner's networks before training, in tests and benchmarks.
PolicyParams RandomPolicy(const PolicyShape& shape, uint64_t seed);

}  // namespace flotilla::policy
