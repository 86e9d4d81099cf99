#pragma once

#include <functional>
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
  // Actor i (from 1) serves Prometheus metrics on actor_metrics_base + i (0: none).
  int actor_metrics_base = 0;
  int actors = 0;
};

// How the supervised processes ended.
struct SupervisorResult {
  int learner_exit = 0;
  int actor_restarts = 0;
  std::string last_learner_line;
  bool finished_on_request = false;  // on_record asked for the end
};

// `flotilla train`'s process supervisor, without any display: starts one learner and N
// actors, reads the learner's --json progress records and hands each to `on_record` (which
// returns true to have the learner finish now, as on SIGTERM: a curriculum promotion),
// drains the actors' output so their pipes never fill, restarts an actor that dies, and
// on SIGINT/SIGTERM stops the learner (which checkpoints and evaluates), then the actors.
class TrainSupervisor {
 public:
  using OnRecord = std::function<bool(const learner::ProgressRecord&)>;

  TrainSupervisor(SupervisedRun run, OnRecord on_record)
      : run_(std::move(run)), on_record_(std::move(on_record)) {}

  // Runs until the learner exits. Errors: a process that cannot be started.
  Result<SupervisorResult> Run(const StopSignal& stop);

 private:
  Result<std::unique_ptr<Subprocess>> StartActor(int id) const;
  void Handle(const std::string& line, SupervisorResult* result);
  bool finish_ = false;  // on_record asked the learner to finish

  SupervisedRun run_;
  OnRecord on_record_;
};

}  // namespace flotilla::tools
