// flotilla-learner: receives transitions over DDS, trains MADDPG, publishes policy weights.
#include <CLI/CLI.hpp>

#include <iostream>

#include "common/guarded_main.h"

#include "common/experiment.h"
#include "common/stop_signal.h"
#include "learner/learner.h"
#include "sim/scenario.h"

namespace {

int Main(int argc, char** argv) {
  flotilla::StopSignal stop;  // first: blocks SIGINT/SIGTERM before any thread starts
  CLI::App app{"flotilla-learner: train MADDPG on transitions streamed by flotilla-actor"};
  std::string config;
  flotilla::learner::LearnerOptions o;
  std::optional<uint32_t> domain;
  app.add_option("--config", config, "experiment .textproto (names its scenario)")->required();
  app.add_option("--run", o.run, "run name: the DDS partition shared with the actors")->required();
  app.add_option("--run-dir", o.run_dir, "where metrics.csv, policy.pb and checkpoint/ go")
      ->required();
  app.add_option("--max-updates", o.max_updates,
                 "stop at this update count, resumed runs included (0: no limit)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--minutes", o.max_minutes, "stop after this many minutes (0: no limit)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--domain", domain, "DDS domain (overrides dds.domain)")
      ->check(CLI::Range(0, 200));
  app.add_flag("--json", o.json, "progress as one JSON object per line on stdout");
  app.add_flag("--resume", o.resume,
               "continue the run in --run-dir from its checkpoint (same update count and "
               "policy version; --config must match the checkpoint's)");
  app.add_option("--init-from", o.init_from,
                 "start from the networks of another run's checkpoint (RUN_DIR; same "
                 "shapes, e.g. the same fleet without obstacles): a curriculum step");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "error: " << e.what() << " (see flotilla-learner --help)\n";
    return 2;
  }
  auto exp = flotilla::LoadExperiment(config);
  if (!exp.ok()) {
    std::cerr << "error: " << exp.status().message() << "\n";
    return 2;
  }
  flotilla::ExperimentConfig e = std::move(exp).value();
  if (domain) e.domain = *domain;
  auto scenario = flotilla::sim::LoadScenario(e.scenario_path);
  if (!scenario.ok()) {
    std::cerr << "error: " << config << ": scenario_file: " << scenario.status().message() << "\n";
    return 2;
  }
  auto d = flotilla::dds::Domain::Open(e.domain);
  if (!d.ok()) {
    std::cerr << "error: " << d.status().message() << "\n";
    return 1;
  }
  auto learner = flotilla::learner::Learner::Create(d.value(), scenario.value(), e, o);
  if (!learner.ok()) {
    std::cerr << "error: " << learner.status().message() << "\n";
    return 2;
  }
  if (flotilla::Status s = learner.value()->Run(stop.flag()); !s.ok()) {
    std::cerr << "error: " << s.message() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return flotilla::GuardedMain(Main, argc, argv); }
