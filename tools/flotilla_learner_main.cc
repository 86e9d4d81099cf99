// flotilla-learner: receives transitions over DDS, trains MADDPG, publishes policy weights.
#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

#include "common/exit_code.h"
#include "common/guarded_main.h"
#include "common/log.h"
#include "common/stop_signal.h"
#include "learner/learner.h"
#include "learner/progress.h"
#include "tools/process_setup.h"

namespace {

int Main(int argc, char** argv) {
  using flotilla::log::Fail;
  flotilla::StopSignal stop;  // first: catches SIGINT/SIGTERM before any thread starts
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
  if (std::optional<int> done = flotilla::tools::ParseFlags(app, argc, argv)) return *done;
  if (flotilla::Status s = flotilla::tools::CheckRunName(o.run); !s.ok()) return Fail(s);
  auto run = flotilla::tools::LoadRun(config, overrides);
  if (!run.ok()) return Fail(run.status());
  auto domain = flotilla::tools::OpenDomain(run.value().experiment);
  if (!domain.ok()) return Fail(domain.status());
  std::unique_ptr<flotilla::learner::ProgressLogger> progress;
  if (json) {
    progress = std::make_unique<flotilla::learner::JsonLinesLogger>(std::cout);
  } else {
    progress = std::make_unique<flotilla::learner::ConsoleLogger>(std::cout);
  }
  auto learner = flotilla::learner::Learner::Create(domain.value(), run.value().scenario,
                                                    run.value().experiment, o, progress.get());
  if (!learner.ok()) return Fail(learner.status());
  if (flotilla::Status s = learner.value()->Run(stop.flag()); !s.ok()) return Fail(s);
  return flotilla::kExitOk;
}

}  // namespace

int main(int argc, char** argv) { return flotilla::GuardedMain(Main, argc, argv); }
