#pragma once

#include <spdlog/spdlog.h>

#include <string>
#include <utility>

#include "common/exit_code.h"
#include "common/status.h"

namespace flotilla::log {

// Process diagnostics on stderr, one line each, with the process name and a level:
// `flotilla-learner: error: <what>`. Machine-readable output (--json) goes to stdout and
// never through here. The executables call Init() first thing in main.
void Init(const std::string& process_name);

template <typename... Args>
void Info(spdlog::format_string_t<Args...> fmt, Args&&... args) {
  spdlog::info(fmt, std::forward<Args>(args)...);
}
template <typename... Args>
void Warn(spdlog::format_string_t<Args...> fmt, Args&&... args) {
  spdlog::warn(fmt, std::forward<Args>(args)...);
}
template <typename... Args>
void Error(spdlog::format_string_t<Args...> fmt, Args&&... args) {
  spdlog::error(fmt, std::forward<Args>(args)...);
}

// Reports a failed Status as one error line and returns the exit code for its kind.
int Fail(const Status& s);

}  // namespace flotilla::log
