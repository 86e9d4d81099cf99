#pragma once

#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"
#include "common/stop_signal.h"
#include "common/subprocess.h"
#include "learner/progress.h"

namespace flotilla::tools {

// What the supervisor starts: the two executables' argument lists (without the actor id,
// which it adds), and how many actors.
struct SupervisedRun {
  std::vector<std::string> learner_args;
  std::vector<std::string> actor_args;
  // Actor id -> command words put before its argument list (`ip netns exec host2`, `ssh n2`).
  std::map<int, std::vector<std::string>> actor_wrap;
  // A learner killed by a signal (a crash, the OOM killer, kill -9) before its final
  // checkpoint is started again with these arguments (they resume it from its checkpoint),
  // at most max_learner_restarts times.
  std::function<std::vector<std::string>()> learner_restart_args;
  int max_learner_restarts = 0;
  // Each actor's stdout is appended to log_dir/actor-<id>.log ("": dropped).
  std::string log_dir;
  // Actor i (from 1) serves Prometheus metrics on actor_metrics_base + i (0: none).
  int actor_metrics_base = 0;
  int actors = 0;
};

// How the supervised processes ended.
struct SupervisorResult {
  // The learner's work is done: it exited 0, or it died by a signal after writing its final
  // checkpoint and policy (its "final" record).
  bool learner_done = false;
  int learner_exit = 0;    // of its last life: the exit code, or 128 + signal
  int learner_signal = 0;  // the signal that ended its last life (0: it exited)
  int actor_restarts = 0;
  int learner_restarts = 0;
  std::string last_learner_line;
  bool finished_on_request = false;  // on_record asked for the end
};

// `flotilla train`'s process supervisor, without any display: starts one learner and N
// actors, reads the learner's --json progress records and hands each to `on_record` (which
// returns true to have the learner finish now, as on SIGTERM: a curriculum promotion),
// drains the actors' output into their logs so their pipes never fill, restarts an actor
// that dies, tells a learner that died by a signal after its final checkpoint (done) from
// one that died before it (resumed from its checkpoint), and on SIGINT/SIGTERM stops the
// learner (which checkpoints and evaluates), then the actors.
class TrainSupervisor {
 public:
  using OnRecord = std::function<bool(const learner::ProgressRecord&)>;

  TrainSupervisor(SupervisedRun run, OnRecord on_record)
      : run_(std::move(run)), on_record_(std::move(on_record)) {}

  // Runs until the learner's work is done or it failed. Errors: a process that cannot be
  // started.
  Result<SupervisorResult> Run(const StopSignal& stop);

 private:
  Result<std::unique_ptr<Subprocess>> StartActor(int id) const;
  void LogActorLine(int id, const std::string& line);
  // Logs the lines the actor printed, each waited for at most `wait` (0: only those there).
  void LogActorOutput(int id, Subprocess* actor, std::chrono::milliseconds wait);
  void Handle(const std::string& line, SupervisorResult* result);
  // Judges an exited learner, with one line for a death by a signal; true: resume it.
  bool AfterLearnerExit(const Subprocess& learner, const StopSignal& stop,
                        SupervisorResult* result);

  // What the supervisor saw of the current learner process.
  struct LearnerLife {
    int lines = 0;               // its stop handler is up once it printed one
    bool final_written = false;  // its "final" record arrived
    bool asked_to_stop = false;  // it was sent SIGTERM
  };
  LearnerLife life_;
  bool finish_ = false;  // on_record asked the learner to finish

  SupervisedRun run_;
  OnRecord on_record_;
  std::map<int, std::unique_ptr<std::FILE, int (*)(std::FILE*)>> actor_logs_;
};

}  // namespace flotilla::tools
