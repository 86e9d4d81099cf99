#pragma once

#include "common/env_spec.h"
#include "sim/scenario.h"

namespace flotilla::sim {

// The transition shape of `cfg`: its K, observation size (sim/observation.h) and the
// action size of every USV.
EnvSpec MakeEnvSpec(const ScenarioConfig& cfg);

}  // namespace flotilla::sim
