// flotilla-learner: receives transitions over DDS, trains MADDPG, publishes policy weights.
#include <signal.h>

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <random>
#include <string>

#include "common/exit_code.h"
#include "common/exit_deadline.h"
#include "common/guarded_main.h"
#include "common/log.h"
#include "common/stop_signal.h"
#include "common/subprocess.h"
#include "learner/learner.h"
#include "learner/learner_group.h"
#include "learner/progress.h"
#include "tools/process/group_flags.h"
#include "tools/process/learner_metrics.h"
#include "tools/process/process_setup.h"

namespace {

// Passes every progress record on and mirrors it on the Prometheus endpoint.
class MetricsTee : public flotilla::learner::ProgressLogger {
 public:
  MetricsTee(flotilla::learner::ProgressLogger* next, std::string run,
             flotilla::tools::MetricsExporter* metrics)
      : next_(next), run_(std::move(run)), metrics_(metrics) {}
  void Write(const flotilla::learner::ProgressRecord& r) override {
    next_->Write(r);
    flotilla::tools::ExportLearnerProgress(r, run_, metrics_);
  }

 private:
  flotilla::learner::ProgressLogger* next_;
  std::string run_;
  flotilla::tools::MetricsExporter* metrics_;
};

int Main(int argc, char** argv) {
  using flotilla::log::Fail;
  flotilla::StopSignal stop;  // first: catches SIGINT/SIGTERM before any thread starts
  // A learner group's collectives write to peers' TCP sockets: a rank that died must fail
  // the write with EPIPE (one clear line), not kill this rank by SIGPIPE.
  ::signal(SIGPIPE, SIG_IGN);
  flotilla::log::Init("flotilla-learner");
  CLI::App app{"train MADDPG on transitions streamed by flotilla-actor", "flotilla-learner"};
  std::string config;
  flotilla::tools::SettingOverrides overrides;
  flotilla::learner::LearnerOptions o;
  bool json = false;
  flotilla::tools::AddRunFlags(app, "actors", &config, &o.run, &overrides);
  app.add_option("--run-dir", o.run_dir, "where metrics.csv, policy.pb and checkpoint/ go")
      ->required();
  app.add_option("--max-updates", o.max_updates,
                 "stop at this update count, resumed runs included (0: no limit)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--minutes", o.max_minutes, "stop after this many minutes (0: no limit)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--seed", overrides.learner_seed,
                 "seed of network initialisation and replay sampling (overrides learner.seed)");
  app.add_flag("--json", json, "progress as one JSON object per line on stdout");
  app.add_flag("--resume", o.resume,
               "continue the run in --run-dir from its checkpoint (same update count and "
               "policy version; --config must match the checkpoint's)");
  app.add_option("--init-from", o.init_from,
                 "start from the networks of another run's checkpoint (RUN_DIR; same "
                 "shapes, e.g. the same fleet without obstacles): a curriculum step");
  bool resume_if_present = false;
  app.add_flag("--resume-if-present", resume_if_present,
               "--resume when --run-dir holds a checkpoint, else start afresh (for systemd "
               "and Kubernetes, which restart the same command)")
      ->excludes("--resume");
  flotilla::tools::MetricsFlags metrics_flags;
  flotilla::tools::AddMetricsFlags(app, &metrics_flags);
  flotilla::tools::GroupFlags group_flags;
  flotilla::tools::AddGroupFlags(app, &group_flags);
  bool dry_run = false;
  app.add_flag("--dry-run", dry_run,
               "load and check the flags and the experiment, say what would run, and exit "
               "(no DDS)");
  if (std::optional<int> done = flotilla::tools::ParseFlags(app, argc, argv)) return *done;
  if (flotilla::Status s = flotilla::tools::CheckRunName(o.run); !s.ok()) return Fail(s);
  o.host = flotilla::HostName();
  // Not a training seed: only tells this life's PolicyWeights from a predecessor's.
  std::random_device entropy;
  o.incarnation = (static_cast<uint64_t>(entropy()) << 32) | entropy();
  auto run = flotilla::tools::LoadRun(config, overrides);
  if (!run.ok()) return Fail(run.status());
  const int replicas = run.value().experiment.learner.replicas;
  flotilla::tools::GroupPlace place;
  if (replicas > 1) {
    auto p = flotilla::tools::ResolveGroupPlace(group_flags, replicas, o.host);
    if (!p.ok()) return Fail(p.status());
    place = std::move(p).value();
  }
  // Each rank keeps its checkpoint in its own folder (rank 0's is the run's).
  const std::string own_dir = flotilla::RankRunDir(o.run_dir, place.rank);
  if (resume_if_present) {
    o.resume = std::filesystem::exists(own_dir + "/checkpoint/manifest.textproto");
  }
  if (dry_run) {
    const std::string validation =
        run.value().validation ? ", validation scenario " + run.value().validation->name : "";
    const std::string rank = replicas > 1 ? " as rank " + std::to_string(place.rank) + " of " +
                                                std::to_string(replicas) + " (store " +
                                                group_flags.store + ")"
                                          : "";
    std::printf(
        "flotilla-learner: would %s run '%s' (%s, scenario %s%s) in %s%s on DDS domain %u\n",
        o.resume ? "resume" : "start", o.run.c_str(), config.c_str(),
        run.value().scenario.name.c_str(), validation.c_str(), o.run_dir.c_str(), rank.c_str(),
        run.value().experiment.domain);
    return flotilla::kExitOk;
  }
  auto metrics = flotilla::tools::StartMetrics(metrics_flags);
  if (!metrics.ok()) return Fail(metrics.status());
  auto domain = flotilla::tools::OpenDomain(run.value().experiment, "learner");
  if (!domain.ok()) return Fail(domain.status());
  std::unique_ptr<flotilla::learner::ProgressLogger> progress;
  if (json) {
    progress = std::make_unique<flotilla::learner::JsonLinesLogger>(std::cout);
  } else {
    progress = std::make_unique<flotilla::learner::ConsoleLogger>(std::cout);
  }
  std::unique_ptr<MetricsTee> tee;
  if (metrics.value()) {
    tee = std::make_unique<MetricsTee>(progress.get(), o.run, metrics.value().get());
  }
  flotilla::learner::ProgressLogger* out = tee ? tee.get() : progress.get();
  std::unique_ptr<flotilla::learner::LearnerGroup> group;
  if (replicas > 1) {
    flotilla::learner::GroupSettings g;
    g.rank = place.rank;
    g.world_size = replicas;
    g.store_host = place.store_host;
    g.store_port = place.store_port;
    g.bind_host = group_flags.bind;
    g.timeout = std::chrono::milliseconds(static_cast<int64_t>(group_flags.timeout_s * 1000));
    // Rank 0 tells where its store listens before it waits for the others (who may need
    // the port: `flotilla train --learners` reads it from this record).
    auto joined = flotilla::learner::LearnerGroup::Join(g, [&](uint16_t port) {
      flotilla::learner::ProgressRecord r;
      r.event = "group";
      r.rank = 0;
      r.world_size = replicas;
      r.group_store_port = port;
      progress->Write(r);
    });
    if (!joined.ok()) return Fail(joined.status());
    group = std::move(joined).value();
    flotilla::log::Info("rank {} of {} joined the group through {}:{}", place.rank, replicas,
                        place.store_host, group->store_port());
  }
  const std::optional<flotilla::sim::ScenarioConfig>& validation = run.value().validation;
  if (validation) {
    flotilla::log::Info("evaluations run on the validation scenario '{}'", validation->name);
  }
  auto learner = flotilla::learner::Learner::Create(
      domain.value(), run.value().scenario, run.value().experiment, o, out,
      validation ? &*validation : nullptr, group.get());
  if (!learner.ok()) return Fail(learner.status());
  if (flotilla::Status s = learner.value()->Run(stop.flag()); !s.ok()) return Fail(s);
  // The checkpoint and policy are written; only the DDS teardown is left, which can hang
  // when the interface vanished (as in the actor).
  flotilla::ExitIfStillRunningAfter(std::chrono::milliseconds(2000), flotilla::kExitOk);
  return flotilla::kExitOk;
}

}  // namespace

int main(int argc, char** argv) { return flotilla::GuardedMain(Main, argc, argv); }
