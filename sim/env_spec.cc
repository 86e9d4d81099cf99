#include "sim/env_spec.h"

#include "sim/env.h"
#include "sim/observation.h"

namespace flotilla::sim {

EnvSpec MakeEnvSpec(const ScenarioConfig& cfg) {
  return {cfg.agent_rows(), ObservationWriter::Dim(cfg), Env::kActionDim};
}

}  // namespace flotilla::sim
