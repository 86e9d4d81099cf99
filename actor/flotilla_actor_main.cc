// flotilla-actor: runs E simulated envs and K decentralised policies, streams transitions to
// the learner over DDS, picks up new policy weights, reports ActorStatus.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include <optional>
#include "common/guarded_main.h"

#include "actor/actor.h"
#include "common/experiment.h"
#include "common/json_line.h"
#include "common/stop_signal.h"
#include "sim/scenario.h"

namespace {

struct Flags {
  std::string config;
  std::string run;
  uint32_t actor_id = 0;
  std::optional<int> envs;
  std::optional<uint64_t> seed;
  std::optional<uint32_t> domain;
  int64_t max_steps = 0;
  bool json = false;
};

void PrintStatus(const flotilla_msg_ActorStatus& s, bool json) {
  if (json) {
    flotilla::JsonLine j;
    j.Add("actor_id", static_cast<int64_t>(s.actor_id))
        .Add("env_steps", static_cast<int64_t>(s.env_steps))
        .Add("env_steps_per_s", s.env_steps_per_s)
        .Add("episodes", static_cast<int64_t>(s.episodes))
        .Add("mean_return", s.mean_return)
        .Add("success_rate", s.success_rate)
        .Add("collision_rate", s.collision_rate)
        .Add("policy_version", static_cast<int64_t>(s.policy_version))
        .Add("weights_rejected", static_cast<int64_t>(s.weights_rejected))
        .Add("write_timeouts", static_cast<int64_t>(s.write_timeouts))
        .Add("transitions_sent", static_cast<int64_t>(s.transitions_sent))
        .Add("transitions_queued", static_cast<int64_t>(s.transitions_queued))
        .Add("transitions_dropped", static_cast<int64_t>(s.transitions_dropped))
        .Add("waiting_for_weights", static_cast<bool>(s.waiting_for_weights))
        .Add("stopping", static_cast<bool>(s.stopping))
        .Add("throttled", static_cast<bool>(s.throttled));
    std::cout << j.str() << std::endl;
  } else {
    std::printf(
        "actor %u: %llu env steps (%.0f/s), %llu episodes, return %.2f, success %.2f, "
        "policy v%llu, sent %llu, queued %llu, dropped %llu, timeouts %llu%s\n",
        s.actor_id, static_cast<unsigned long long>(s.env_steps), s.env_steps_per_s,
        static_cast<unsigned long long>(s.episodes), s.mean_return, s.success_rate,
        static_cast<unsigned long long>(s.policy_version),
        static_cast<unsigned long long>(s.transitions_sent),
        static_cast<unsigned long long>(s.transitions_queued),
        static_cast<unsigned long long>(s.transitions_dropped),
        static_cast<unsigned long long>(s.write_timeouts),
        s.stopping ? " (stopping)" : (s.throttled ? " (paused: the learner is behind)" : ""));
    std::fflush(stdout);
  }
}

int Run(const Flags& f, const flotilla::StopSignal& stop) {
  flotilla::Result<flotilla::ExperimentConfig> exp = flotilla::LoadExperiment(f.config);
  if (!exp.ok()) {
    std::cerr << "error: " << exp.status().message() << "\n";
    return 2;
  }
  flotilla::ExperimentConfig e = std::move(exp).value();
  if (f.envs) e.actor.envs = *f.envs;
  if (f.seed) e.actor.seed = *f.seed;
  if (f.domain) e.domain = *f.domain;
  flotilla::Result<flotilla::sim::ScenarioConfig> scenario =
      flotilla::sim::LoadScenario(e.scenario_path);
  if (!scenario.ok()) {
    std::cerr << "error: " << f.config << ": scenario_file: " << scenario.status().message()
              << "\n";
    return 2;
  }
  auto domain = flotilla::dds::Domain::Open(e.domain);
  if (!domain.ok()) {
    std::cerr << "error: " << domain.status().message() << "\n";
    return 1;
  }
  flotilla::actor::ActorOptions options{f.run, f.actor_id, f.max_steps};
  const bool json = f.json;
  auto actor = flotilla::actor::Actor::Create(
      domain.value(), scenario.value(), e, options,
      [json](const flotilla_msg_ActorStatus& s) { PrintStatus(s, json); });
  if (!actor.ok()) {
    std::cerr << "error: " << actor.status().message() << "\n";
    return 1;
  }
  actor.value()->Run(stop.flag());
  return 0;
}

}  // namespace

int Main(int argc, char** argv) {
  flotilla::StopSignal stop;  // first: blocks SIGINT/SIGTERM before any thread starts
  CLI::App app{"flotilla-actor: run simulated USV fleets and stream transitions to a learner"};
  Flags f;
  app.add_option("--config", f.config, "experiment .textproto (names its scenario)")->required();
  app.add_option("--run", f.run, "run name: the DDS partition shared with the learner")->required();
  app.add_option("--actor-id", f.actor_id, "this actor's id, unique within the run")
      ->capture_default_str();
  app.add_option("--envs", f.envs, "environments (overrides actor.envs)")
      ->check(CLI::Range(1, 65536));
  app.add_option("--seed", f.seed, "seed (overrides actor.seed)");
  app.add_option("--domain", f.domain, "DDS domain (overrides dds.domain)")
      ->check(CLI::Range(0, 200));
  app.add_option("--max-steps", f.max_steps, "stop after this many env steps (0: until signalled)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--json", f.json, "status as one JSON object per line on stdout");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "error: " << e.what() << " (see flotilla-actor --help)\n";
    return 2;
  }
  if (f.run.empty() || f.run.find_first_of("*?[]\\") != std::string::npos) {
    std::cerr << "error: --run: must be non-empty without wildcard characters\n";
    return 2;
  }
  try {
    return Run(f, stop);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}

int main(int argc, char** argv) { return flotilla::GuardedMain(Main, argc, argv); }
