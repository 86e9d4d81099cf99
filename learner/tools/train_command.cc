#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "common/experiment.h"
#include "common/json_line.h"
#include "common/stop_signal.h"
#include "common/subprocess.h"
#include "learner/tools/commands.h"

namespace flotilla::tools {
namespace {

using Clock = std::chrono::steady_clock;

struct TrainFlags {
  std::string config;
  int actors = 2;
  int envs_per_actor = 0;  // 0: the experiment's
  std::string run_dir;
  int64_t max_updates = 0;
  double minutes = 0;
  bool resume = false;
  std::string init_from;
};

std::string Executable(const std::string& name) {
  const std::string self = SelfExecutable();
  return self.substr(0, self.find_last_of('/') + 1) + name;
}

// One box: a learner and N actors on the loopback configuration under a run name of
// their own; restarts dead actors, stops all on Ctrl-C, shows one progress line.
int RunTrain(const TrainFlags& f) {
  StopSignal stop;
  Result<ExperimentConfig> exp = LoadExperiment(f.config);
  if (!exp.ok()) {
    std::cerr << "error: " << exp.status().message() << "\n";
    return 2;
  }
  if (f.resume && f.run_dir.empty()) {
    std::cerr << "error: --resume needs --run-dir: the run folder holding checkpoint/\n";
    return 2;
  }
  if (f.max_updates == 0 && f.minutes == 0) {
    std::cerr << "error: give --max-updates N or --minutes M (training has no natural end)\n";
    return 2;
  }
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", std::localtime(&now));
  const std::string name = (exp.value().name.empty() ? "run" : exp.value().name);
  const std::string run = name + "-" + stamp + "-" + std::to_string(getpid());
  const std::string run_dir = f.run_dir.empty() ? "runs/" + run : f.run_dir;
  std::system(("mkdir -p '" + run_dir + "'").c_str());
  const std::string domain = std::to_string(1 + getpid() % 200);

  std::vector<std::string> learner_args = {Executable("flotilla-learner"),
                                           "--config",
                                           f.config,
                                           "--run",
                                           run,
                                           "--run-dir",
                                           run_dir,
                                           "--domain",
                                           domain,
                                           "--json"};
  if (f.max_updates > 0) {
    learner_args.insert(learner_args.end(), {"--max-updates", std::to_string(f.max_updates)});
  }
  if (f.minutes > 0) {
    learner_args.insert(learner_args.end(), {"--minutes", std::to_string(f.minutes)});
  }
  if (f.resume) learner_args.push_back("--resume");
  if (!f.init_from.empty()) learner_args.insert(learner_args.end(), {"--init-from", f.init_from});
  auto learner = Subprocess::Spawn(learner_args, true);
  if (!learner.ok()) {
    std::cerr << "error: " << learner.status().message() << "\n";
    return 1;
  }
  auto start_actor = [&](int id) {
    std::vector<std::string> args = {
        Executable("flotilla-actor"), "--config", f.config, "--run", run, "--actor-id",
        std::to_string(id),           "--domain", domain,   "--json"};
    if (f.envs_per_actor > 0) args.insert(args.end(), {"--envs", std::to_string(f.envs_per_actor)});
    // The actors' status lines are not shown; they are in the learner's progress.
    return Subprocess::Spawn(args, true);
  };
  std::vector<std::unique_ptr<Subprocess>> actors;
  for (int a = 0; a < f.actors; ++a) {
    auto p = start_actor(a + 1);
    if (!p.ok()) {
      std::cerr << "error: " << p.status().message() << "\n";
      return 1;
    }
    actors.push_back(std::make_unique<Subprocess>(std::move(p).value()));
  }
  std::printf("run %s: 1 learner + %d actors on DDS domain %s (loopback), run dir %s\n",
              run.c_str(), f.actors, domain.c_str(), run_dir.c_str());
  std::fflush(stdout);
  // The learner's last line, last evaluation and last checkpoint (its --json events).
  std::string last_line, last_eval, last_checkpoint;
  auto is = [](const std::string& line, const char* event) {
    return line.find(std::string("\"event\":\"") + event + "\"") != std::string::npos;
  };
  auto note = [&](const std::string& line) {
    last_line = line;
    if (is(line, "eval") || is(line, "final")) last_eval = line;
    if (is(line, "checkpoint")) last_checkpoint = line;
  };
  int restarts = 0;
  const auto started = Clock::now();
  bool learner_done = false;
  while (!learner_done) {
    if (stop.stopped()) {
      learner.value().Signal(SIGTERM);
      break;
    }
    // Drain actor output so their pipes never fill; restart any that died.
    for (size_t a = 0; a < actors.size(); ++a) {
      while (actors[a]->ReadLine(std::chrono::milliseconds(0))) {
      }
      if (actors[a]->Exited()) {
        std::fprintf(stderr, "\nactor %zu died; restarting it\n", a + 1);
        auto p = start_actor(static_cast<int>(a) + 1);
        if (p.ok()) actors[a] = std::make_unique<Subprocess>(std::move(p).value());
        ++restarts;
      }
    }
    std::optional<std::string> line = learner.value().ReadLine(std::chrono::milliseconds(200));
    if (!line) {
      // The learner closes its stdout when it exits.
      learner_done = learner.value().at_eof();
      continue;
    }
    note(*line);
    if (is(*line, "resumed")) {
      std::printf("resumed from %s/checkpoint at update %.0f (policy version %.0f, replay %.0f)\n",
                  run_dir.c_str(), JsonNumber(*line, "updates"),
                  JsonNumber(*line, "policy_version"), JsonNumber(*line, "replay_size"));
    }
    if (is(*line, "checkpoint")) continue;  // not a progress line
    const double wall = std::chrono::duration<double>(Clock::now() - started).count();
    double left = -1;
    if (f.minutes > 0) left = f.minutes * 60 - wall;
    if (f.max_updates > 0 && JsonNumber(*line, "updates_per_s") > 0) {
      const double by_updates =
          (f.max_updates - JsonNumber(*line, "updates")) / JsonNumber(*line, "updates_per_s");
      left = left < 0 ? by_updates : std::min(left, by_updates);
    }
    std::printf(
        "\rupdates %7.0f | %6.0f transitions/s | %5.1f updates/s | lag %7.1f | "
        "eval success %5.2f collisions %4.2f | %4.0fs left   ",
        JsonNumber(*line, "updates"), JsonNumber(*line, "transitions_per_s"),
        JsonNumber(*line, "updates_per_s"), JsonNumber(*line, "lag_mean"),
        JsonNumber(*line, "eval_success_rate"), JsonNumber(*line, "eval_usv_collision_rate"),
        std::max(0.0, left));
    std::fflush(stdout);
  }
  // After Ctrl-C the learner still evaluates and checkpoints: read what it says about it.
  while (std::optional<std::string> line = learner.value().ReadLine(std::chrono::seconds(600))) {
    note(*line);
  }
  const int learner_rc = learner.value().Wait();
  for (auto& a : actors) a->Signal(SIGTERM);
  for (auto& a : actors) a->Wait();
  std::printf("\n");
  if (learner_rc != 0) {
    std::fprintf(stderr, "error: the learner failed (exit %d); its last output: %s\n", learner_rc,
                 last_line.c_str());
    return 1;
  }
  std::printf(
      "final evaluation: success %.3f, USV collision rate %.3f, mean return %.2f "
      "(%d episodes, held-out seeds)\n",
      JsonNumber(last_eval, "eval_success_rate"), JsonNumber(last_eval, "eval_usv_collision_rate"),
      JsonNumber(last_eval, "eval_mean_return"), exp.value().learner.eval_episodes);
  std::printf("policy:  %s/policy.pb\nmetrics: %s/metrics.csv\n", run_dir.c_str(), run_dir.c_str());
  std::printf(
      "checkpoint: %s/checkpoint (update %.0f; continue with flotilla train --resume "
      "--run-dir %s --config %s --minutes M)\nactor restarts: %d\n",
      run_dir.c_str(), JsonNumber(last_checkpoint, "updates"), run_dir.c_str(), f.config.c_str(),
      restarts);
  std::printf("compare: flotilla eval --policy %s/policy.pb --config %s --episodes 500\n",
              run_dir.c_str(), exp.value().scenario_path.c_str());
  return 0;
}

}  // namespace

void AddTrainCommand(CLI::App& app, int* exit_code) {
  auto f = std::make_shared<TrainFlags>();
  CLI::App* cmd = app.add_subcommand(
      "train", "Train on this box: one flotilla-learner and N flotilla-actor processes");
  cmd->add_option("--config", f->config, "experiment .textproto")->required();
  cmd->add_option("--actors", f->actors, "actor processes")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_option("--envs-per-actor", f->envs_per_actor, "overrides actor.envs")
      ->check(CLI::Range(1, 65536));
  cmd->add_option("--run-dir", f->run_dir, "default runs/<name>-<time>-<pid>");
  cmd->add_option("--max-updates", f->max_updates, "stop after this many updates")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--minutes", f->minutes, "stop after this many minutes")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--resume", f->resume,
                "continue the run in --run-dir from its checkpoint (--max-updates counts the "
                "updates of the whole run)");
  cmd->add_option("--init-from", f->init_from,
                  "start from the networks of another run's checkpoint (its RUN_DIR)");
  cmd->callback([f, exit_code] { *exit_code = RunTrain(*f); });
}

}  // namespace flotilla::tools
