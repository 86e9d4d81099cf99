// flotilla-actor: runs E simulated envs and K decentralised policies, streams transitions to
// the learner over DDS, picks up new policy weights, reports ActorStatus.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <random>
#include <string>

#include "actor/actor.h"
#include "common/exit_code.h"
#include "common/exit_deadline.h"
#include "common/guarded_main.h"
#include "common/log.h"
#include "common/stop_signal.h"
#include "common/subprocess.h"
#include "tools/process/actor_metrics.h"
#include "tools/process/process_setup.h"

namespace {

void PrintStatus(const flotilla_msg_ActorStatus& s, bool json) {
  if (json) {
    const nlohmann::ordered_json j = {
        {"actor_id", s.actor_id},
        {"env_steps", s.env_steps},
        {"env_steps_per_s", s.env_steps_per_s},
        {"env_steps_per_s_avg", s.env_steps_per_s_avg},
        {"throttled_share", s.throttled_share},
        {"throttled_share_avg", s.throttled_share_avg},
        {"episodes", s.episodes},
        {"mean_return", s.mean_return},
        {"success_rate", s.success_rate},
        {"collision_rate", s.collision_rate},
        {"policy_version", s.policy_version},
        {"learner_incarnation", s.learner_incarnation},
        {"host", s.host},
        {"pid", s.pid},
        {"weights_rejected", s.weights_rejected},
        {"write_timeouts", s.write_timeouts},
        {"actor_incarnation", s.actor_incarnation},
        {"transitions_sent", s.transitions_sent},
        {"transitions_acked", s.transitions_acked},
        {"transitions_resent", s.transitions_resent},
        {"transitions_released", s.transitions_released},
        {"transitions_queued", s.transitions_queued},
        {"transitions_dropped", s.transitions_dropped},
        {"waiting_for_weights", static_cast<bool>(s.waiting_for_weights)},
        {"stopping", static_cast<bool>(s.stopping)},
        {"throttled", static_cast<bool>(s.throttled)},
        {"learner_pace", s.learner_pace}};
    std::cout << j.dump() << std::endl;
  } else {
    char pace[48] = "";
    if (s.learner_pace > 0) std::snprintf(pace, sizeof(pace), ", paced to %.0f/s", s.learner_pace);
    std::printf(
        "actor %u: %llu env steps (%.0f/s over 10 s, %.0f/s since the start, throttled %.0f%%%s), "
        "%llu episodes, return %.2f, success %.2f, policy v%llu, sent %llu, queued %llu, "
        "dropped %llu, timeouts %llu%s\n",
        s.actor_id, static_cast<unsigned long long>(s.env_steps), s.env_steps_per_s,
        s.env_steps_per_s_avg, 100 * s.throttled_share, pace,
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
  CLI::Option* id_flag =
      app.add_option("--actor-id", options.actor_id, "this actor's id, unique within the run")
          ->capture_default_str();
  bool id_from_host = false;
  std::string tag;
  app.add_flag("--actor-id-from-host", id_from_host,
               "take the id from a hash of the host name and --actor-tag (Kubernetes pods and "
               "systemd instances, which all run the same command)")
      ->excludes(id_flag);
  app.add_option("--actor-tag", tag, "with --actor-id-from-host: tells actors on one host apart");
  flotilla::tools::MetricsFlags metrics_flags;
  flotilla::tools::AddMetricsFlags(app, &metrics_flags);
  bool dry_run = false;
  app.add_flag("--dry-run", dry_run,
               "load and check the flags and the experiment, say what would run, and exit "
               "(no DDS)");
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
  options.host = flotilla::HostName();
  // Not a seed: tells this life's sequence numbers from a predecessor's (never 0).
  std::random_device entropy;
  options.incarnation = ((static_cast<uint64_t>(entropy()) << 32) | entropy()) | 1;
  if (id_from_host) options.actor_id = flotilla::tools::ActorIdFromHost(options.host, tag);
  auto run = flotilla::tools::LoadRun(config, overrides);
  if (!run.ok()) return Fail(run.status());
  options.learner_replicas = run.value().experiment.learner.replicas;
  if (dry_run) {
    const int shards = options.learner_replicas;
    const std::string shard =
        shards > 1
            ? ", learner rank " + std::to_string(options.actor_id % static_cast<uint32_t>(shards)) +
                  " of " + std::to_string(shards)
            : "";
    std::printf(
        "flotilla-actor: would run actor %u of run '%s' (%s, scenario %s, %d envs%s) on "
        "DDS domain %u\n",
        options.actor_id, options.run.c_str(), config.c_str(), run.value().scenario.name.c_str(),
        run.value().experiment.actor.envs, shard.c_str(), run.value().experiment.domain);
    return flotilla::kExitOk;
  }
  auto metrics = flotilla::tools::StartMetrics(metrics_flags);
  if (!metrics.ok()) return Fail(metrics.status());
  flotilla::tools::MetricsExporter* exporter = metrics.value().get();
  auto domain = flotilla::tools::OpenDomain(run.value().experiment, "actor");
  if (!domain.ok()) return Fail(domain.status());
  auto actor = flotilla::actor::Actor::Create(domain.value(), run.value().scenario,
                                              run.value().experiment.actor, options,
                                              [json, exporter](const flotilla_msg_ActorStatus& s) {
                                                PrintStatus(s, json);
                                                if (exporter != nullptr)
                                                  flotilla::tools::ExportActorStatus(s, exporter);
                                              });
  if (!actor.ok()) return Fail(actor.status());
  actor.value()->Run(stop.flag());
  // Run drained what it could (2 s at most) and published the final status; only the DDS
  // teardown is left, and SIGTERM must end the actor within 5 s whatever the network does.
  flotilla::ExitIfStillRunningAfter(std::chrono::milliseconds(2000), flotilla::kExitOk);
  return flotilla::kExitOk;
}

}  // namespace

int main(int argc, char** argv) { return flotilla::GuardedMain(Main, argc, argv); }
