#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "common/dds/domain.h"
#include "common/experiment.h"
#include "common/status.h"
#include "sim/scenario.h"
#include "tools/process/metrics_exporter.h"

namespace flotilla::tools {

// The convention both process mains follow. Settings live in the experiment file (and the
// scenario file it names); a flag overrides a setting only where its help says
// "(overrides <field>)", and that is applied right after loading, here, before anything is
// built. Options that say what one process should do (run name, run dir, actor id, limits,
// --json, --resume) are flags only and never in a file. The DDS configuration comes from
// the CYCLONEDDS_URI environment variable (cluster users export it); without it,
// loopback only.
struct SettingOverrides {
  std::optional<uint32_t> domain;        // dds.domain
  std::optional<int> envs;               // actor.envs
  std::optional<uint64_t> seed;          // actor.seed
  std::optional<uint64_t> learner_seed;  // learner.seed
  // scenario_file (as given, not relative to the experiment): a curriculum stage's
  std::optional<std::string> scenario;
  std::optional<std::string> security_dir;  // dds.security_dir (as given)
  std::optional<int> learner_replicas;      // learner.replicas (flotilla train --learners)
};

// A process's validated experiment with the overrides applied, and its scenario.
struct LoadedRun {
  ExperimentConfig experiment;
  sim::ScenarioConfig scenario;
  // learner.validation_scenario_file, loaded when `scenario` is the experiment's own
  // scenario_file (a curriculum stage evaluates on its own scenario).
  std::optional<sim::ScenarioConfig> validation;
};

// Errors (bad input) name the file, line and field.
Result<LoadedRun> LoadRun(const std::string& experiment_path, const SettingOverrides& overrides);

// Opens the experiment's DDS domain with the configuration CYCLONEDDS_URI names, or the
// built-in loopback one; with a security directory, as `role` (learner, actor, monitor).
Result<dds::Domain> OpenDomain(const ExperimentConfig& experiment, const std::string& role);
Result<dds::Domain> OpenDomain(uint32_t domain_id, const std::string& security_dir = "",
                               const std::string& role = "");

// --metrics-port / --metrics-address, the same on both process mains.
struct MetricsFlags {
  std::optional<int> port;  // none: no endpoint
  std::string address = "127.0.0.1";
};
void AddMetricsFlags(CLI::App& app, MetricsFlags* flags);
// The Prometheus endpoint the flags ask for, or nullptr without --metrics-port.
Result<std::unique_ptr<MetricsExporter>> StartMetrics(const MetricsFlags& flags);

// The executable `name` beside the running one (build/bin/flotilla-learner next to
// build/bin/flotilla): the supervisor and the benchmarks start the processes with it.
std::string SiblingExecutable(const std::string& name);

// An actor id in [1, 2^31) from the host name and a tag (FNV-1a): stable across restarts of
// one pod or unit, distinct between hosts with high probability.
uint32_t ActorIdFromHost(const std::string& host, const std::string& tag);

// A run name is a DDS partition: non-empty, without wildcard characters.
Status CheckRunName(const std::string& run);

// Adds the flags both process mains take: --config, --run (shared with `peer`, the other
// side), --domain, --scenario and --security-dir.
void AddRunFlags(CLI::App& app, const std::string& peer, std::string* config, std::string* run,
                 SettingOverrides* overrides);
// Parses the command line: nullopt to go on, or the exit code to leave with (help printed,
// or a bad flag reported as one line).
std::optional<int> ParseFlags(CLI::App& app, int argc, char** argv);

}  // namespace flotilla::tools
