#pragma once

#include <CLI/CLI.hpp>

namespace flotilla::tools {

// `flotilla bench learner`: MADDPG updates per second on synthetic replay data.
void AddBenchLearnerCommand(CLI::App& bench, int* exit_code);
// `flotilla train`: a learner and N actors on this box, supervised.
void AddTrainCommand(CLI::App& app, int* exit_code);

}  // namespace flotilla::tools
