// flotilla-actor: runs E simulated envs and K decentralised policies, streams transitions to
// the learner over DDS, picks up new policy weights, reports ActorStatus.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

#include "actor/actor.h"
#include "common/exit_code.h"
#include "common/guarded_main.h"
#include "common/log.h"
#include "common/stop_signal.h"
#include "tools/process_setup.h"

namespace {

void PrintStatus(const flotilla_msg_ActorStatus& s, bool json) {
  if (json) {
    const nlohmann::ordered_json j = {
        {"actor_id", s.actor_id},
        {"env_steps", s.env_steps},
        {"env_steps_per_s", s.env_steps_per_s},
        {"episodes", s.episodes},
        {"mean_return", s.mean_return},
        {"success_rate", s.success_rate},
        {"collision_rate", s.collision_rate},
        {"policy_version", s.policy_version},
        {"weights_rejected", s.weights_rejected},
        {"write_timeouts", s.write_timeouts},
        {"transitions_sent", s.transitions_sent},
        {"transitions_queued", s.transitions_queued},
        {"transitions_dropped", s.transitions_dropped},
        {"waiting_for_weights", static_cast<bool>(s.waiting_for_weights)},
        {"stopping", static_cast<bool>(s.stopping)},
        {"throttled", static_cast<bool>(s.throttled)}};
    std::cout << j.dump() << std::endl;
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

int Main(int argc, char** argv) {
  using flotilla::log::Fail;
  flotilla::StopSignal stop;  // first: catches SIGINT/SIGTERM before any thread starts
  flotilla::log::Init("flotilla-actor");
  CLI::App app{"run simulated USV fleets and stream transitions to a learner", "flotilla-actor"};
  std::string config;
  flotilla::tools::SettingOverrides overrides;
  flotilla::actor::ActorOptions options;
  bool json = false;
  flotilla::tools::AddRunFlags(app, "learner", &config, &options.run, &overrides);
  app.add_option("--actor-id", options.actor_id, "this actor's id, unique within the run")
      ->capture_default_str();
  app.add_option("--envs", overrides.envs, "environments (overrides actor.envs)")
      ->check(CLI::Range(1, 65536));
  app.add_option("--seed", overrides.seed, "seed (overrides actor.seed)");
  app.add_option("--max-steps", options.max_steps,
                 "stop after this many env steps (0: until signalled)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--json", json, "status as one JSON object per line on stdout");
  if (std::optional<int> done = flotilla::tools::ParseFlags(app, argc, argv)) return *done;
  if (flotilla::Status s = flotilla::tools::CheckRunName(options.run); !s.ok()) return Fail(s);
  auto run = flotilla::tools::LoadRun(config, overrides);
  if (!run.ok()) return Fail(run.status());
  auto domain = flotilla::tools::OpenDomain(run.value().experiment);
  if (!domain.ok()) return Fail(domain.status());
  auto actor = flotilla::actor::Actor::Create(
      domain.value(), run.value().scenario, run.value().experiment.actor, options,
      [json](const flotilla_msg_ActorStatus& s) { PrintStatus(s, json); });
  if (!actor.ok()) return Fail(actor.status());
  actor.value()->Run(stop.flag());
  return flotilla::kExitOk;
}

}  // namespace

int main(int argc, char** argv) { return flotilla::GuardedMain(Main, argc, argv); }
