#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "common/experiment.h"
#include "common/log.h"
#include "common/stop_signal.h"
#include "common/subprocess.h"
#include "learner/progress.h"
#include "policy/policy_file.h"
#include "sim/env_spec.h"
#include "sim/scenario.h"
#include "tools/cli/commands.h"
#include "tools/cli/promotion_watch.h"
#include "tools/cli/train_supervisor.h"
#include "tools/process/process_setup.h"

namespace flotilla::tools {
namespace {

using Clock = std::chrono::steady_clock;

struct TrainFlags {
  std::string config;
  int actors = 2;
  int learners = 0;        // 0: the experiment's learner.replicas
  int envs_per_actor = 0;  // 0: the experiment's
  std::string run_dir;
  int64_t max_updates = 0;
  double minutes = 0;
  bool resume = false;
  std::string init_from;
  std::optional<uint64_t> seed;
  int metrics_port = 0;                 // learner's; actor i gets metrics_port + i
  std::string security_dir;             // passed to both executables (overrides dds.security_dir)
  int learner_restarts = 3;             // a learner killed by a signal is resumed this many times
  std::vector<std::string> actor_wrap;  // "ID:COMMAND WORDS"
};

// --actor-wrap "ID:COMMAND": actor ID is started through COMMAND's words.
Result<std::map<int, std::vector<std::string>>> ParseActorWraps(const TrainFlags& f) {
  std::map<int, std::vector<std::string>> out;
  for (const std::string& w : f.actor_wrap) {
    const size_t colon = w.find(':');
    int id = 0;
    if (colon != std::string::npos) {
      try {
        id = std::stoi(w.substr(0, colon));
      } catch (const std::exception&) {
        id = 0;
      }
    }
    std::vector<std::string> words;
    std::istringstream in(colon == std::string::npos ? "" : w.substr(colon + 1));
    for (std::string word; in >> word;) words.push_back(word);
    if (id < 1 || id > f.actors || words.empty()) {
      return Status::BadInput("--actor-wrap '" + w + "': want ID:COMMAND with ID in 1.." +
                              std::to_string(f.actors) + ", e.g. 3:'ip netns exec host3'");
    }
    out[id] = std::move(words);
  }
  return out;
}

// One learner run of the command: a curriculum stage or the experiment's own scenario.
struct Stage {
  std::string label;  // "stage 1/2 (paper_3usv_open)" or "" for a run without curriculum
  std::string scenario_path;
  std::string run_dir;
  CurriculumStage promotion;  // unused for the final stage
  bool final = false;
};

// The progress view: one line rewritten in place from the learner's records, and the
// summary at the end. Knows nothing of processes.
class TrainView {
 public:
  explicit TrainView(const TrainFlags& f) : f_(f), started_(Clock::now()) {}

  void StartStage(const Stage& stage) {
    stage_ = &stage;
    last_eval_ = last_checkpoint_ = learner::ProgressRecord();
  }

  void Show(const learner::ProgressRecord& r) {
    if (r.event == "eval" || r.event == "final") last_eval_ = r;
    if (r.event == "checkpoint") {
      last_checkpoint_ = r;
      return;  // not a progress line
    }
    if (r.event == "resumed") {
      std::printf("resumed from %s/checkpoint at update %lld (policy version %llu, replay %lld)\n",
                  stage_->run_dir.c_str(), static_cast<long long>(r.updates),
                  static_cast<unsigned long long>(r.policy_version),
                  static_cast<long long>(r.replay_size));
    }
    double left = -1;
    if (f_.minutes > 0) left = f_.minutes * 60 - Elapsed();
    if (stage_->final && f_.max_updates > 0 && r.updates_per_s > 0) {
      const double by_updates = (f_.max_updates - r.updates) / r.updates_per_s;
      left = left < 0 ? by_updates : std::min(left, by_updates);
    }
    // Rates over the last 10 s: actors paused by the rate limiter send in bursts. The pace is
    // what the learner asks each actor to hold ("-": at will).
    char pace[16] = "-";
    if (r.actor_pace > 0) std::snprintf(pace, sizeof(pace), "%.0f/s", r.actor_pace);
    std::printf(
        "\r%s%supdates %7lld | %6.0f transitions/s | %5.1f updates/s | actors paced %7s, "
        "throttled %3.0f%% | lag %7.1f | eval success %5.2f collisions %4.2f | %4.0fs left   ",
        stage_->label.c_str(), stage_->label.empty() ? "" : ": ", static_cast<long long>(r.updates),
        r.transitions_per_s, r.updates_per_s, pace, 100 * r.actor_throttled_share.value_or(0),
        r.lag_mean, r.eval_success_rate.value_or(-1), r.eval_usv_collision_rate.value_or(-1),
        std::max(0.0, left));
    std::fflush(stdout);
  }

  double Elapsed() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }
  const learner::ProgressRecord& last_eval() const { return last_eval_; }

  void Summary(const ExperimentConfig& e, int restarts, int learner_restarts) const {
    std::printf("\n");
    std::printf(
        "final evaluation: success %.3f, USV collision rate %.3f, mean return %.2f "
        "(%d episodes, held-out seeds)\n",
        last_eval_.eval_success_rate.value_or(-1), last_eval_.eval_usv_collision_rate.value_or(-1),
        last_eval_.eval_mean_return.value_or(0), e.learner.eval_episodes);
    std::printf("policy:  %s/policy.pb\n", stage_->run_dir.c_str());
    policy::PolicyMeta best;
    const std::string best_path = stage_->run_dir + "/best_policy.pb";
    if (policy::LoadPolicy(best_path, &best).ok()) {
      std::printf("best:    %s (version %llu, evaluation success %.3f, USV collision rate %.3f)\n",
                  best_path.c_str(), static_cast<unsigned long long>(best.version),
                  best.eval_success_rate, best.eval_usv_collision_rate);
    }
    std::printf("metrics: %s/metrics.csv\n", stage_->run_dir.c_str());
    std::printf(
        "checkpoint: %s/checkpoint (update %lld; continue with flotilla train --resume "
        "--run-dir %s --config %s --minutes M)\nactor restarts: %d, learner restarts: %d\n",
        stage_->run_dir.c_str(), static_cast<long long>(last_checkpoint_.updates),
        f_.run_dir.c_str(), f_.config.c_str(), restarts, learner_restarts);
    std::printf("compare: flotilla eval --policy %s/policy.pb --config %s --episodes 500\n",
                stage_->run_dir.c_str(), stage_->scenario_path.c_str());
  }

 private:
  const TrainFlags& f_;
  const Clock::time_point started_;
  const Stage* stage_ = nullptr;
  learner::ProgressRecord last_eval_, last_checkpoint_;
};

bool Exists(const std::string& path) {
  std::error_code ec;
  return std::filesystem::exists(path, ec);
}

// The learner runs of the command: the curriculum's stages, each in RUN_DIR/stage-N-NAME,
// then the experiment's scenario in RUN_DIR. Every stage must give the final shapes, since
// each starts from the previous one's networks.
Result<std::vector<Stage>> PlanStages(const ExperimentConfig& e, const std::string& run_dir) {
  Result<sim::ScenarioConfig> last = sim::LoadScenario(e.scenario_path);
  if (!last.ok()) return last.status().Prefixed("scenario_file: ");
  const EnvSpec spec = sim::MakeEnvSpec(last.value());
  std::vector<Stage> stages;
  const size_t n = e.curriculum.size() + 1;
  for (size_t i = 0; i < e.curriculum.size(); ++i) {
    const std::string field = "curriculum[" + std::to_string(i) + "].scenario_file: ";
    Result<sim::ScenarioConfig> sc = sim::LoadScenario(e.curriculum[i].scenario_path);
    if (!sc.ok()) return sc.status().Prefixed(field);
    const EnvSpec s = sim::MakeEnvSpec(sc.value());
    if (s != spec) {
      return Status::BadInput(
          field + e.curriculum[i].scenario_path + " gives " + std::to_string(s.num_agents) +
          " agents x " + std::to_string(s.obs_dim) + " observations, scenario_file " +
          std::to_string(spec.num_agents) + " x " + std::to_string(spec.obs_dim) +
          ": a stage must match (set observed_obstacles to the final scenario's)");
    }
    const std::string name = sc.value().name.empty() ? "stage" : sc.value().name;
    stages.push_back(
        {"stage " + std::to_string(i + 1) + "/" + std::to_string(n) + " (" + name + ")",
         e.curriculum[i].scenario_path, run_dir + "/stage-" + std::to_string(i + 1) + "-" + name,
         e.curriculum[i], false});
  }
  Stage final{"", e.scenario_path, run_dir, {}, true};
  if (!stages.empty()) {
    final.label = "stage " + std::to_string(n) + "/" + std::to_string(n) + " (" +
                  (last.value().name.empty() ? "final" : last.value().name) + ")";
  }
  stages.push_back(final);
  return stages;
}

// One box: a learner and N actors on the loopback configuration under a run name of
// their own, supervised, with one progress line; stage after stage for a curriculum.
int RunTrain(TrainFlags f) {
  StopSignal stop;
  Result<ExperimentConfig> exp = LoadExperiment(f.config);
  if (!exp.ok()) return log::Fail(exp.status());
  const int learners = f.learners > 0 ? f.learners : exp.value().learner.replicas;
  const TrainerSettings& trainer = exp.value().learner.trainer;
  if (const std::string problem =
          ReplicasProblem(learners, trainer.batch_size,
                          trainer.algorithm == TrainerSettings::Algorithm::kReinforce);
      !problem.empty()) {
    return log::Fail(
        Status::BadInput(f.config + ": --learners " + std::to_string(learners) + " " + problem));
  }
  if (f.actors < learners) {
    return log::Fail(Status::BadInput(
        "--actors " + std::to_string(f.actors) + " is fewer than the " + std::to_string(learners) +
        " learners: each learner trains on the shard of its own actors (actor i feeds learner "
        "i mod " +
        std::to_string(learners) + "); give --actors " + std::to_string(learners) + " or more"));
  }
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
  Result<std::vector<Stage>> planned = PlanStages(exp.value(), f.run_dir);
  if (!planned.ok()) return log::Fail(planned.status().Prefixed(f.config + ": "));
  const std::vector<Stage>& stages = planned.value();
  const std::string domain = std::to_string(1 + getpid() % 200);

  Result<std::map<int, std::vector<std::string>>> wraps = ParseActorWraps(f);
  if (!wraps.ok()) return log::Fail(wraps.status());
  TrainView view(f);
  const char* uri = std::getenv("CYCLONEDDS_URI");
  std::printf("run %s: %d learner%s + %d actors on DDS domain %s (%s), run dir %s\n", run.c_str(),
              learners, learners > 1 ? "s (one data-parallel group)" : "", f.actors, domain.c_str(),
              uri && *uri ? uri : "loopback", f.run_dir.c_str());
  // Curriculum stages run as RUN-s1, RUN-s2...: the pattern follows them all.
  const std::string security = f.security_dir.empty() ? exp.value().security_dir : f.security_dir;
  std::printf("watch it: %s top --run '%s*' --domain %s%s\n", SelfExecutable().c_str(), run.c_str(),
              domain.c_str(), security.empty() ? "" : (" --security-dir " + security).c_str());
  std::fflush(stdout);
  std::string init_from = f.init_from;
  int restarts = 0, learner_restarts = 0;
  // --minutes ran out before the last stage: the run continues with --resume.
  auto out_of_time = [&f](const std::string& what) {
    std::printf("\n");
    log::Error(
        "{} within --minutes {}; continue with flotilla train --resume --run-dir {} "
        "--config {} --minutes M",
        what, f.minutes, f.run_dir, f.config);
    return kExitFailure;
  };
  for (size_t i = 0; i < stages.size(); ++i) {
    const Stage& stage = stages[i];
    const std::string promoted_marker = stage.run_dir + "/promoted";
    if (!stage.final && Exists(promoted_marker)) {
      std::printf("%s: promoted in an earlier invocation; starting from %s\n", stage.label.c_str(),
                  stage.run_dir.c_str());
      init_from = stage.run_dir;
      continue;
    }
    std::error_code ec;
    std::filesystem::create_directories(stage.run_dir, ec);
    if (ec) return log::Fail(Status::Io(stage.run_dir + ": cannot create: " + ec.message()));
    const bool resume = f.resume && Exists(stage.run_dir + "/checkpoint");
    const std::string stage_run = stage.final ? run : run + "-s" + std::to_string(i + 1);
    SupervisedRun processes;
    processes.actors = f.actors;
    processes.learners = learners;
    // What both executables are told: the run, its stage and the seed.
    std::vector<std::string> shared = {"--config",          f.config, "--scenario",
                                       stage.scenario_path, "--run",  stage_run,
                                       "--domain",          domain,   "--json"};
    if (f.seed) shared.insert(shared.end(), {"--seed", std::to_string(*f.seed)});
    if (!f.security_dir.empty()) shared.insert(shared.end(), {"--security-dir", f.security_dir});
    if (f.learners > 0) {
      shared.insert(shared.end(), {"--learner-replicas", std::to_string(f.learners)});
    }
    // The learner's arguments but its time and how it starts: a first start and a restart
    // (resumed, with the time that is left: its --minutes counts its own life) add those.
    std::vector<std::string> base = {SiblingExecutable("flotilla-learner"), "--run-dir",
                                     stage.run_dir};
    base.insert(base.end(), shared.begin(), shared.end());
    const int64_t max_updates = stage.final ? f.max_updates : stage.promotion.max_updates;
    if (max_updates > 0) base.insert(base.end(), {"--max-updates", std::to_string(max_updates)});
    auto learner_args = [&f, &init_from, base](bool resume_now, double minutes_left) {
      std::vector<std::string> args = base;
      if (f.minutes > 0) args.insert(args.end(), {"--minutes", std::to_string(minutes_left)});
      if (resume_now) {
        args.push_back("--resume");
      } else if (!init_from.empty()) {
        args.insert(args.end(), {"--init-from", init_from});
      }
      return args;
    };
    const double left = f.minutes - view.Elapsed() / 60;
    if (f.minutes > 0 && left <= 0) return out_of_time("no time left for " + stage.label);
    processes.learner_args = learner_args(resume, left);
    processes.learner_restart_args = [&f, &view, learner_args,
                                      manifest = stage.run_dir + "/checkpoint/manifest.textproto"] {
      return learner_args(Exists(manifest), std::max(0.05, f.minutes - view.Elapsed() / 60));
    };
    processes.max_learner_restarts = f.learner_restarts;
    processes.log_dir = stage.run_dir;
    processes.actor_wrap = wraps.value();
    processes.actor_args = {SiblingExecutable("flotilla-actor")};
    processes.actor_args.insert(processes.actor_args.end(), shared.begin(), shared.end());
    if (f.envs_per_actor > 0) {
      processes.actor_args.insert(processes.actor_args.end(),
                                  {"--envs", std::to_string(f.envs_per_actor)});
    }
    if (f.metrics_port > 0) {
      processes.actor_metrics_base = f.metrics_port;
      processes.learner_metrics_port = f.metrics_port;
    }
    if (!stage.label.empty()) {
      std::printf("%s%s: %s\n", i > 0 ? "\n" : "", stage.label.c_str(), stage.run_dir.c_str());
    }
    view.StartStage(stage);
    PromotionWatch promotion(stage.promotion);
    learner::ProgressRecord last;
    TrainSupervisor supervisor(processes, [&](const learner::ProgressRecord& r) {
      view.Show(r);
      last = r;
      return !stage.final && promotion.Met(r);
    });
    Result<SupervisorResult> result = supervisor.Run(stop);
    if (!result.ok()) return log::Fail(result.status());
    restarts += result.value().actor_restarts;
    learner_restarts += result.value().learner_restarts;
    if (const SupervisorResult& r = result.value(); !r.learner_done) {
      std::printf("\n");
      log::Error("the learner failed ({}); its last output: {}",
                 r.learner_signal != 0 ? SignalName(r.learner_signal)
                                       : "exit " + std::to_string(r.learner_exit),
                 r.last_learner_line);
      return kExitFailure;
    }
    if (stage.final || stop.stopped()) break;
    std::string reason;
    if (result.value().finished_on_request) {
      char buf[128];
      std::snprintf(buf, sizeof(buf), "evaluation success >= %.3g in %d evaluation(s) in a row",
                    stage.promotion.promote_success, stage.promotion.promote_evals);
      reason = buf;
    } else if (stage.promotion.max_updates > 0 && last.updates >= stage.promotion.max_updates) {
      reason = "reached max_updates " + std::to_string(stage.promotion.max_updates);
    } else {
      return out_of_time(stage.label + " did not reach its promotion condition");
    }
    if (Status s = WriteFileAtomically(promoted_marker, reason + "\n"); !s.ok())
      return log::Fail(s);
    std::printf("\n%s promoted at update %lld: %s (final evaluation success %.3f)\n",
                stage.label.c_str(), static_cast<long long>(last.updates), reason.c_str(),
                view.last_eval().eval_success_rate.value_or(-1));
    init_from = stage.run_dir;
  }
  view.Summary(exp.value(), restarts, learner_restarts);
  return kExitOk;
}

}  // namespace

void AddTrainCommand(CLI::App& app, int* exit_code) {
  auto f = std::make_shared<TrainFlags>();
  CLI::App* cmd = app.add_subcommand(
      "train",
      "Train on this box: one flotilla-learner (or a group of --learners) and N flotilla-actor "
      "processes");
  cmd->add_option("--config", f->config, "experiment .textproto")->required();
  cmd->add_option("--actors", f->actors, "actor processes")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_option("--learners", f->learners,
                  "learner processes as one data-parallel group, each on the replay shard of "
                  "its actors (overrides learner.replicas)")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--envs-per-actor", f->envs_per_actor, "overrides actor.envs")
      ->check(CLI::Range(1, 65536));
  cmd->add_option("--run-dir", f->run_dir, "default runs/<name>-<time>-<pid>");
  cmd->add_option("--max-updates", f->max_updates, "stop after this many updates")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--minutes", f->minutes, "stop after this many minutes")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", f->seed,
                  "training seed: overrides actor.seed and learner.seed (one per training seed "
                  "of a comparison)");
  cmd->add_flag("--resume", f->resume,
                "continue the run in --run-dir from its checkpoint (--max-updates counts the "
                "updates of the whole run)");
  cmd->add_option("--init-from", f->init_from,
                  "start from the networks of another run's checkpoint (its RUN_DIR)");
  cmd->add_option("--metrics-port", f->metrics_port,
                  "Prometheus metrics: the learner on this port, actor i on this port + i "
                  "(127.0.0.1)")
      ->check(CLI::Range(1, 65000));
  cmd->add_option("--security-dir", f->security_dir,
                  "DDS Security material from deploy/security/make-certs.sh, for the learner and "
                  "every actor (overrides dds.security_dir)");
  cmd->add_option("--learner-restarts", f->learner_restarts,
                  "a learner killed by a signal (crash, OOM killer, kill -9) before its final "
                  "checkpoint is resumed from its checkpoint at most this many times (after it, "
                  "its stage counts as done)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--actor-wrap", f->actor_wrap,
                  "ID:COMMAND starts actor ID through COMMAND's words, e.g. "
                  "3:'ip netns exec host3' or 2:'ssh node2' (repeatable)");
  cmd->callback([f, exit_code] { *exit_code = RunTrain(*f); });
}

}  // namespace flotilla::tools
