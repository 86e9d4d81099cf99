#include "sim/controller.h"

namespace flotilla::sim {

void RandomController::Act(const Env& env, const float* /*obs*/, float* actions) {
  for (int i = 0; i < env.num_usvs() * Env::kActionDim; ++i) actions[i] = rng_.Uniform(-1.0f, 1.0f);
}

}  // namespace flotilla::sim
