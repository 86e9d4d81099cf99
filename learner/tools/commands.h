#pragma once

#include <CLI/CLI.hpp>

namespace flotilla::tools {

// `flotilla bench learner`: MADDPG updates per second on synthetic replay data.
void AddBenchLearnerCommand(CLI::App& bench, int* exit_code);

}  // namespace flotilla::tools
