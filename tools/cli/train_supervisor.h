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
  // The learner (rank 0) serves its metrics on this port, rank r > 0 on this port + actors
  // + r, after the actors' (0: none).
  int learner_metrics_port = 0;
  int actors = 0;
  // Learner processes in the data-parallel group (learner.replicas). With more than one,
  // the learner arguments start rank 0 with its store on a free loopback port; once its
  // "group" record names the port, ranks 1.. start with the same arguments joining it, and
  // their output goes to log_dir/learner-rank-N.log. A rank that dies by a signal breaks the
  // group: every rank is then resumed from its checkpoint, as one learner would be.
  int learners = 1;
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
  int group_store_port = 0;          // the last group's (learners > 1)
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
  // Starts a learner life: rank 0 (and, once it names its store, the other ranks).
  Result<std::unique_ptr<Subprocess>> StartLearner(std::vector<std::string> args);
  Status StartFollowers(int store_port);
  // Logs the other ranks' output; notes a rank that died by a signal.
  void TendFollowers(std::chrono::milliseconds wait);
  // After rank 0 exited: waits for the other ranks to end (they stop at the same update or
  // fail on their next all-reduce), killing any still running after `grace`.
  void EndFollowers(std::chrono::milliseconds grace);
  void LogLine(const std::string& file, const std::string& line);
  // Logs the lines a process printed, each waited for at most `wait` (0: only those there).
  void LogOutput(const std::string& file, Subprocess* p, std::chrono::milliseconds wait);
  void Handle(const std::string& line, SupervisorResult* result);
  // Judges an exited learner, with one line for a death by a signal; true: resume it.
  bool AfterLearnerExit(const Subprocess& learner, const StopSignal& stop,
                        SupervisorResult* result);

  // What the supervisor saw of the current learner process.
  struct LearnerLife {
    int lines = 0;                  // its stop handler is up once it printed one
    bool final_written = false;     // its "final" record arrived
    bool asked_to_stop = false;     // it was sent SIGTERM
    std::vector<std::string> args;  // rank 0's; the other ranks' add their rank and store
    int store_port = 0;             // rank 0's "group" record's (0: none yet)
    // Ranks 1.. of the group (learners > 1), and the signal that ended one (0: none).
    std::vector<std::unique_ptr<Subprocess>> followers;
    int follower_signal = 0;
  };
  LearnerLife life_;
  bool finish_ = false;  // on_record asked the learner to finish

  SupervisedRun run_;
  OnRecord on_record_;
  std::map<std::string, std::unique_ptr<std::FILE, int (*)(std::FILE*)>> logs_;
};

}  // namespace flotilla::tools
