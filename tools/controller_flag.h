#pragma once

#include <memory>
#include <string>

#include "common/status.h"
#include "sim/controller.h"
#include "sim/scenario.h"

namespace flotilla::tools {

// The controllers `--controller` names.
inline constexpr const char* kControllerNames = "apf|random";

// Builds the controller named by --controller; errors name the flag and the choices.
Result<std::unique_ptr<sim::Controller>> MakeController(const std::string& name, uint64_t seed);

// What eval and render both start from: the scenario of --config and the --controller.
struct ControlledScenario {
  sim::ScenarioConfig scenario;
  std::unique_ptr<sim::Controller> controller;
};

// Loads both; errors name the file or flag. A non-empty `policy` (a policy.pb) replaces the
// named controller.
Result<ControlledScenario> LoadControlled(const std::string& config_path,
                                          const std::string& controller, uint64_t seed,
                                          const std::string& policy = "");

}  // namespace flotilla::tools
