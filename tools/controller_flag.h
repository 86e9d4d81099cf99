#pragma once

#include <CLI/CLI.hpp>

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

// The flags eval and render share: which scenario, which controller or learned policy,
// which episodes.
struct ControllerFlags {
  std::string config;
  std::string controller = "apf";
  std::string policy;  // a policy.pb; replaces --controller
  uint64_t seed = 1;
  // What the output calls the controller.
  std::string Label() const { return policy.empty() ? controller : "policy:" + policy; }
};
void AddControllerFlags(CLI::App* cmd, ControllerFlags* flags, const std::string& seed_help);

// Loads both; errors name the file or flag. A non-empty `policy` (a policy.pb) replaces the
// named controller.
Result<ControlledScenario> LoadControlled(const ControllerFlags& flags);

}  // namespace flotilla::tools
