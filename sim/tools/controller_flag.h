#pragma once

#include <memory>
#include <string>

#include "common/status.h"
#include "sim/controller.h"

namespace flotilla::tools {

// The controllers `--controller` names.
inline constexpr const char* kControllerNames = "apf|random";

// Builds the controller named by --controller; errors name the flag and the choices.
Result<std::unique_ptr<sim::Controller>> MakeController(const std::string& name, uint64_t seed);

}  // namespace flotilla::tools
