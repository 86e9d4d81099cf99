#pragma once

#include "common/env_spec.h"
#include "common/policy_params.h"
#include "sim/scenario.h"

namespace flotilla::sim {

// The transition shape of `cfg`: its K, observation size (sim/observation.h) and the
// action size of every USV.
EnvSpec MakeEnvSpec(const ScenarioConfig& cfg);

// The entity groups of cfg's observation rows for a set-based actor: with SLOTS, the other
// targets, the obstacles (when observed) and the other USVs; empty for other observations.
EntityLayout MakeEntityLayout(const ScenarioConfig& cfg);

}  // namespace flotilla::sim
