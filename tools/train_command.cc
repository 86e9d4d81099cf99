#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/experiment.h"
#include "common/log.h"
#include "common/stop_signal.h"
#include "common/subprocess.h"
#include "learner/progress.h"
#include "tools/commands.h"
#include "tools/train_supervisor.h"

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

// The progress view: one line rewritten in place from the learner's records, and the
// summary at the end. Knows nothing of processes.
class TrainView {
 public:
  explicit TrainView(const TrainFlags& f) : f_(f), started_(Clock::now()) {}

  void Show(const learner::ProgressRecord& r) {
    if (r.event == "eval" || r.event == "final") last_eval_ = r;
    if (r.event == "checkpoint") {
      last_checkpoint_ = r;
      return;  // not a progress line
    }
    if (r.event == "resumed") {
      std::printf("resumed from %s/checkpoint at update %lld (policy version %llu, replay %lld)\n",
                  f_.run_dir.c_str(), static_cast<long long>(r.updates),
                  static_cast<unsigned long long>(r.policy_version),
                  static_cast<long long>(r.replay_size));
    }
    const double wall = std::chrono::duration<double>(Clock::now() - started_).count();
    double left = -1;
    if (f_.minutes > 0) left = f_.minutes * 60 - wall;
    if (f_.max_updates > 0 && r.updates_per_s > 0) {
      const double by_updates = (f_.max_updates - r.updates) / r.updates_per_s;
      left = left < 0 ? by_updates : std::min(left, by_updates);
    }
    std::printf(
        "\rupdates %7lld | %6.0f transitions/s | %5.1f updates/s | lag %7.1f | "
        "eval success %5.2f collisions %4.2f | %4.0fs left   ",
        static_cast<long long>(r.updates), r.transitions_per_s, r.updates_per_s, r.lag_mean,
        r.eval_success_rate.value_or(-1), r.eval_usv_collision_rate.value_or(-1),
        std::max(0.0, left));
    std::fflush(stdout);
  }

  void Summary(const ExperimentConfig& e, int restarts) const {
    std::printf("\n");
    std::printf(
        "final evaluation: success %.3f, USV collision rate %.3f, mean return %.2f "
        "(%d episodes, held-out seeds)\n",
        last_eval_.eval_success_rate.value_or(-1), last_eval_.eval_usv_collision_rate.value_or(-1),
        last_eval_.eval_mean_return.value_or(0), e.learner.eval_episodes);
    std::printf("policy:  %s/policy.pb\nmetrics: %s/metrics.csv\n", f_.run_dir.c_str(),
                f_.run_dir.c_str());
    std::printf(
        "checkpoint: %s/checkpoint (update %lld; continue with flotilla train --resume "
        "--run-dir %s --config %s --minutes M)\nactor restarts: %d\n",
        f_.run_dir.c_str(), static_cast<long long>(last_checkpoint_.updates), f_.run_dir.c_str(),
        f_.config.c_str(), restarts);
    std::printf("compare: flotilla eval --policy %s/policy.pb --config %s --episodes 500\n",
                f_.run_dir.c_str(), e.scenario_path.c_str());
  }

 private:
  const TrainFlags& f_;
  const Clock::time_point started_;
  learner::ProgressRecord last_eval_, last_checkpoint_;
};

// One box: a learner and N actors on the loopback configuration under a run name of
// their own, supervised, with one progress line.
int RunTrain(TrainFlags f) {
  StopSignal stop;
  Result<ExperimentConfig> exp = LoadExperiment(f.config);
  if (!exp.ok()) return log::Fail(exp.status());
  if (f.resume && f.run_dir.empty()) {
    return log::Fail(
        Status::BadInput("--resume needs --run-dir: the run folder holding checkpoint/"));
  }
  if (f.max_updates == 0 && f.minutes == 0) {
    return log::Fail(
        Status::BadInput("give --max-updates N or --minutes M (training has no natural end)"));
  }
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", std::localtime(&now));
  const std::string name = (exp.value().name.empty() ? "run" : exp.value().name);
  const std::string run = name + "-" + stamp + "-" + std::to_string(getpid());
  if (f.run_dir.empty()) f.run_dir = "runs/" + run;
  std::error_code ec;
  std::filesystem::create_directories(f.run_dir, ec);
  if (ec) return log::Fail(Status::Io(f.run_dir + ": cannot create: " + ec.message()));
  const std::string domain = std::to_string(1 + getpid() % 200);

  SupervisedRun processes;
  processes.actors = f.actors;
  processes.learner_args = {Executable("flotilla-learner"),
                            "--config",
                            f.config,
                            "--run",
                            run,
                            "--run-dir",
                            f.run_dir,
                            "--domain",
                            domain,
                            "--json"};
  std::vector<std::string>& la = processes.learner_args;
  if (f.max_updates > 0) la.insert(la.end(), {"--max-updates", std::to_string(f.max_updates)});
  if (f.minutes > 0) la.insert(la.end(), {"--minutes", std::to_string(f.minutes)});
  if (f.resume) la.push_back("--resume");
  if (!f.init_from.empty()) la.insert(la.end(), {"--init-from", f.init_from});
  processes.actor_args = {Executable("flotilla-actor"),
                          "--config",
                          f.config,
                          "--run",
                          run,
                          "--domain",
                          domain,
                          "--json"};
  if (f.envs_per_actor > 0) {
    processes.actor_args.insert(processes.actor_args.end(),
                                {"--envs", std::to_string(f.envs_per_actor)});
  }
  TrainView view(f);
  std::printf("run %s: 1 learner + %d actors on DDS domain %s (loopback), run dir %s\n",
              run.c_str(), f.actors, domain.c_str(), f.run_dir.c_str());
  std::fflush(stdout);
  TrainSupervisor supervisor(processes,
                             [&view](const learner::ProgressRecord& r) { view.Show(r); });
  Result<SupervisorResult> result = supervisor.Run(stop);
  if (!result.ok()) return log::Fail(result.status());
  if (result.value().learner_exit != 0) {
    std::printf("\n");
    log::Error("the learner failed (exit {}); its last output: {}", result.value().learner_exit,
               result.value().last_learner_line);
    return kExitFailure;
  }
  view.Summary(exp.value(), result.value().actor_restarts);
  return kExitOk;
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
