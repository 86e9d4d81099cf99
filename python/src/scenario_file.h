#pragma once

#include <memory>
#include <string>

#include "python/src/arrays.h"
#include "sim/scenario.h"

namespace flotilla::python {

// A scenario file loaded once and kept at a stable address: envs hold references to it.
inline std::shared_ptr<const sim::ScenarioConfig> LoadScenarioFile(const std::string& path) {
  return std::make_shared<const sim::ScenarioConfig>(Unwrap(sim::LoadScenario(path)));
}

}  // namespace flotilla::python
