#pragma once

#include <CLI/CLI.hpp>

#include "common/exit_code.h"

namespace flotilla::tools {

// Each Add*Command registers a subcommand; the callback it stores sets `exit_code` (the
// values of common/exit_code.h) when the subcommand runs.
void AddTrainCommand(CLI::App& app, int* exit_code);
void AddEvalCommand(CLI::App& app, int* exit_code);
void AddRenderCommand(CLI::App& app, int* exit_code);
// `flotilla plot`: learning curves from runs' metrics.csv (gnuplot).
void AddPlotCommand(CLI::App& app, int* exit_code);
// `flotilla top`: the live table of a run's processes (FleetView over the status topics).
void AddTopCommand(CLI::App& app, int* exit_code);
// `flotilla dds-config`: the cluster template filled for one host.
void AddDdsConfigCommand(CLI::App& app, int* exit_code);
// `flotilla job`: an experiment pipeline from a job file (tools/job/).
void AddJobCommand(CLI::App& app, int* exit_code);
// `flotilla soak`: a training run under chaos (kills, a cut link) and its books.
void AddSoakCommand(CLI::App& app, int* exit_code);
// `flotilla bench`; the benchmarks below register under it.
CLI::App* AddBenchCommand(CLI::App& app, int* exit_code);
// `flotilla bench actor`: one actor's env loop with policy inference and batching.
void AddBenchActorCommand(CLI::App& bench, int* exit_code);
// `flotilla bench transport`: N publisher processes streaming to one TransitionIngest.
// Also registers the hidden `transport-publisher` role the benchmark spawns.
void AddBenchTransportCommand(CLI::App& bench, int* exit_code);
// `flotilla bench learner`: MADDPG updates per second on synthetic replay data.
void AddBenchLearnerCommand(CLI::App& bench, int* exit_code);
// `flotilla bench scale`: one learner's intake from 1..N actor processes (real processes).
void AddBenchScaleCommand(CLI::App& bench, int* exit_code);
// `flotilla bench learn`: learning speed, flotilla train over several seeds for a fixed time.
void AddBenchLearnCommand(CLI::App& bench, int* exit_code);

}  // namespace flotilla::tools
