#pragma once

#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <vector>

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
  std::vector<std::string> policies;  // policy.pb files; replace --controller
  uint64_t seed = 1;
  // How many controllers the flags name: the policies, or the one --controller.
  size_t count() const { return policies.empty() ? 1 : policies.size(); }
  // What the output calls controller i (the JSON form), and its plain name.
  std::string Label(size_t i = 0) const {
    return policies.empty() ? controller : "policy:" + policies[i];
  }
  std::string Name(size_t i = 0) const { return policies.empty() ? controller : policies[i]; }
};
// `max_policies`: how many --policy files the command takes (0: any number).
void AddControllerFlags(CLI::App* cmd, ControllerFlags* flags, const std::string& seed_help,
                        size_t max_policies);

// Loads the scenario and controller i; errors name the file or flag.
Result<ControlledScenario> LoadControlled(const ControllerFlags& flags, size_t i = 0);

}  // namespace flotilla::tools
