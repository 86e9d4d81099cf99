#include "tools/process/process_setup.h"

#include <cstdlib>
#include <filesystem>

#include "common/log.h"
#include "common/subprocess.h"
#include "sim/env_spec.h"

namespace flotilla::tools {

Result<LoadedRun> LoadRun(const std::string& experiment_path, const SettingOverrides& overrides) {
  Result<ExperimentConfig> exp = LoadExperiment(experiment_path);
  if (!exp.ok()) return exp.status();
  LoadedRun run;
  run.experiment = std::move(exp).value();
  if (overrides.domain) run.experiment.domain = *overrides.domain;
  if (overrides.envs) run.experiment.actor.envs = *overrides.envs;
  if (overrides.seed) run.experiment.actor.seed = *overrides.seed;
  if (overrides.learner_seed) {
    run.experiment.learner.seed = *overrides.learner_seed;
    run.experiment.learner.trainer.seed = *overrides.learner_seed;
  }
  if (overrides.learner_replicas) {
    const int r = *overrides.learner_replicas;
    const TrainerSettings& t = run.experiment.learner.trainer;
    const std::string problem =
        ReplicasProblem(r, t.batch_size, t.algorithm == TrainerSettings::Algorithm::kReinforce);
    if (!problem.empty()) {
      return Status::BadInput("--learner-replicas: " + std::to_string(r) + " " + problem);
    }
    run.experiment.learner.replicas = r;
  }
  const std::string exp_scenario_path = run.experiment.scenario_path;
  if (overrides.scenario) run.experiment.scenario_path = *overrides.scenario;
  if (overrides.security_dir) run.experiment.security_dir = *overrides.security_dir;
  Result<sim::ScenarioConfig> scenario = sim::LoadScenario(run.experiment.scenario_path);
  if (!scenario.ok()) {
    return scenario.status().Prefixed(overrides.scenario ? "--scenario: "
                                                         : experiment_path + ": scenario_file: ");
  }
  run.scenario = std::move(scenario).value();
  const std::string& validation = run.experiment.learner.validation_path;
  std::error_code ec;
  const bool own_scenario = !overrides.scenario ||
                            std::filesystem::equivalent(*overrides.scenario, exp_scenario_path, ec);
  if (!validation.empty() && own_scenario) {
    const std::string field = experiment_path + ": learner.validation_scenario_file: ";
    Result<sim::ScenarioConfig> v = sim::LoadScenario(validation);
    if (!v.ok()) return v.status().Prefixed(field);
    const EnvSpec a = sim::MakeEnvSpec(run.scenario), b = sim::MakeEnvSpec(v.value());
    if (a.obs_dim != b.obs_dim || a.action_dim != b.action_dim ||
        sim::MakeEntityLayout(run.scenario).groups != sim::MakeEntityLayout(v.value()).groups) {
      return Status::BadInput(field + validation + " gives observations of " +
                              std::to_string(b.obs_dim) + " values, the training scenario " +
                              std::to_string(a.obs_dim) +
                              ": observe it the same way (observation, observed_neighbours, "
                              "observed_obstacles)");
    }
    run.validation = std::move(v).value();
  }
  return run;
}

Result<dds::Domain> OpenDomain(const ExperimentConfig& experiment, const std::string& role) {
  auto d = OpenDomain(experiment.domain, experiment.security_dir, role);
  return d.ok() || experiment.security_dir.empty() ? std::move(d)
                                                   : d.status().Prefixed("DDS Security: ");
}

Result<dds::Domain> OpenDomain(uint32_t domain_id, const std::string& security_dir,
                               const std::string& role) {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  const std::string configuration = uri == nullptr ? "" : uri;
  if (security_dir.empty()) return dds::Domain::Open(domain_id, configuration);
  auto id = dds::LoadSecurityIdentity(security_dir, role);
  if (!id.ok()) return id.status();
  return dds::Domain::Open(domain_id, configuration, &id.value());
}

void AddRunFlags(CLI::App& app, const std::string& peer, std::string* config, std::string* run,
                 SettingOverrides* overrides) {
  app.add_option("--config", *config, "experiment .textproto (names its scenario)")->required();
  app.add_option("--run", *run, "run name: the DDS partition shared with the " + peer)->required();
  app.add_option("--domain", overrides->domain, "DDS domain (overrides dds.domain)")
      ->check(CLI::Range(0, 200));
  app.add_option("--scenario", overrides->scenario,
                 "scenario .textproto (overrides scenario_file; flotilla train passes each "
                 "curriculum stage's)");
  app.add_option("--security-dir", overrides->security_dir,
                 "DDS Security material from deploy/security/make-certs.sh (overrides "
                 "dds.security_dir)");
  app.add_option("--learner-replicas", overrides->learner_replicas,
                 "learner processes in the data-parallel group (overrides learner.replicas; "
                 "flotilla train --learners passes it to all)")
      ->check(CLI::Range(1, 64));
}

std::optional<int> ParseFlags(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return log::Fail(
        Status::BadInput(std::string(e.what()) + " (see " + app.get_name() + " --help)"));
  }
  return std::nullopt;
}

void AddMetricsFlags(CLI::App& app, MetricsFlags* flags) {
  app.add_option("--metrics-port", flags->port,
                 "serve Prometheus metrics on this port at /metrics (off without it)")
      ->check(CLI::Range(1, 65535));
  app.add_option("--metrics-address", flags->address,
                 "address the metrics endpoint binds (0.0.0.0: every interface)")
      ->capture_default_str();
}

Result<std::unique_ptr<MetricsExporter>> StartMetrics(const MetricsFlags& flags) {
  if (!flags.port) return std::unique_ptr<MetricsExporter>();
  return MetricsExporter::Start(flags.address, *flags.port);
}

std::string SiblingExecutable(const std::string& name) {
  const std::string self = SelfExecutable();
  return self.substr(0, self.find_last_of('/') + 1) + name;
}

uint32_t ActorIdFromHost(const std::string& host, const std::string& tag) {
  uint32_t h = 2166136261u;
  for (char c : host + "/" + tag) {
    h ^= static_cast<uint8_t>(c);
    h *= 16777619u;
  }
  return 1 + h % 2147483647u;
}

Status CheckRunName(const std::string& run) {
  if (run.empty() || run.find_first_of("*?[]\\") != std::string::npos) {
    return Status::BadInput("--run: must be non-empty without wildcard characters");
  }
  return Status::Ok();
}

}  // namespace flotilla::tools
