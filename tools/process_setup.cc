#include "tools/process_setup.h"

#include <cstdlib>

namespace flotilla::tools {

Result<LoadedRun> LoadRun(const std::string& experiment_path, const SettingOverrides& overrides) {
  Result<ExperimentConfig> exp = LoadExperiment(experiment_path);
  if (!exp.ok()) return exp.status();
  LoadedRun run;
  run.experiment = std::move(exp).value();
  if (overrides.domain) run.experiment.domain = *overrides.domain;
  if (overrides.envs) run.experiment.actor.envs = *overrides.envs;
  if (overrides.seed) run.experiment.actor.seed = *overrides.seed;
  Result<sim::ScenarioConfig> scenario = sim::LoadScenario(run.experiment.scenario_path);
  if (!scenario.ok()) return scenario.status().Prefixed(experiment_path + ": scenario_file: ");
  run.scenario = std::move(scenario).value();
  return run;
}

Result<dds::Domain> OpenDomain(const ExperimentConfig& experiment) {
  return OpenDomain(experiment.domain);
}

Result<dds::Domain> OpenDomain(uint32_t domain_id) {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  return dds::Domain::Open(domain_id, uri == nullptr ? "" : uri);
}

Status CheckRunName(const std::string& run) {
  if (run.empty() || run.find_first_of("*?[]\\") != std::string::npos) {
    return Status::BadInput("--run: must be non-empty without wildcard characters");
  }
  return Status::Ok();
}

}  // namespace flotilla::tools
