#pragma once

#include <CLI/CLI.hpp>

namespace flotilla::tools {

// `flotilla bench actor`: one actor's env loop with policy inference and batching.
void AddBenchActorCommand(CLI::App& bench, int* exit_code);
// `flotilla bench transport`: N publisher processes streaming to one TransitionIngest.
// Also registers the hidden `transport-publisher` role the benchmark spawns.
void AddBenchTransportCommand(CLI::App& bench, int* exit_code);

}  // namespace flotilla::tools
