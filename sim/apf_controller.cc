#include "sim/apf_controller.h"

namespace flotilla::sim {

void ApfController::Act(const Env& env, const float* /*obs*/, float* actions) {
  ApfActions(env.config(), env.state(), env.frame(), p_, actions);
}

}  // namespace flotilla::sim
