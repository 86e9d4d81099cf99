#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace flotilla::tools {

// Exit codes shared by every command.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // the work itself failed (I/O, runtime)
inline constexpr int kExitBadInput = 2;  // bad flags or config: the message says which

// Each Add*Command registers a subcommand on `app`; the callback it stores receives the
// exit code through `exit_code` when the subcommand runs.
void AddEvalCommand(CLI::App& app, int* exit_code);
void AddRenderCommand(CLI::App& app, int* exit_code);
// Returns the `bench` subcommand so other folders can add their benchmarks to it.
CLI::App* AddBenchCommand(CLI::App& app, int* exit_code);

}  // namespace flotilla::tools
