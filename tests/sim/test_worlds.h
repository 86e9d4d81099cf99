#pragma once

#include <string>

#include "sim/scenario.h"

namespace flotilla::sim::testing {

// A deploy/configs scenario, loaded (the test fails loudly if it does not load).
ScenarioConfig LoadDeployConfig(const std::string& name);

// A small valid USV scenario: K USVs starting near (0, -0.6), targets on a line at y = 0.5.
ScenarioConfig SimpleScenario(int k);

}  // namespace flotilla::sim::testing
