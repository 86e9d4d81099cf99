#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/windowed_rate.h"
#include "learner/checkpoint.h"
#include "learner/durable_ingest.h"
#include "learner/episode_assembler.h"
#include "learner/evaluator.h"
#include "learner/learner_io.h"
#include "learner/progress.h"
#include "learner/rate_limiter.h"
#include "learner/replay_table.h"
#include "learner/trainer.h"
#include "learner/update_loop.h"

namespace flotilla::learner {

// Who the learner process is, for its reports.
struct LearnerIdentity {
  std::string run;
  uint64_t incarnation = 0;
  std::string host;
  int rank = 0;  // in its data-parallel group
  int world_size = 1;
};

// The learner's reports. Data path: the parts it reads (trainer, loop, replay table, limiter
// or assembler, the ingest's counters, the durable ingest) and what it keeps itself (the
// rates over the last 10 s and since its start, the newest evaluation, the actors' reported
// figures)
// -> Record: one ProgressRecord of the run's state for every output (console or --json,
// metrics.csv) -> PublishStatus: the LearnerStatus with the acknowledgements and the actors'
// pace. Training thread only.
class LearnerReporter {
 public:
  // What it reads; each must outlive it. replay and limiter, or episodes, may be null.
  struct Sources {
    const Trainer* trainer = nullptr;
    const UpdateLoop* loop = nullptr;
    const ReplayTable* replay = nullptr;
    const RateLimiter* limiter = nullptr;
    const EpisodeAssembler* episodes = nullptr;
    const BatchSource* batches = nullptr;
    const DurableIngest* durable = nullptr;
    const RunCounters* before = nullptr;  // what the run did before this process resumed it
  };
  LearnerReporter(Sources sources, LearnerIdentity identity, StatusSink publish,
                  ActorStatusSource take_actor_status);

  ProgressRecord Record(const std::string& event, double wall_s) const;
  void PublishStatus();
  // Reads the actors' newest figures (before a record that reports them).
  void ReadActorStatus();
  // A status period ended at `now`: the rates up to it (over the last 10 s, and since the
  // reporter was made).
  void EndPeriod(WindowedRate::Clock::time_point now);
  // Logs an actor whose data starts to arrive, stops (gone) or comes back.
  void ReportActorPresence(const std::vector<ProgressRecord::ActorIngest>& actors);

  void SetEval(EvalResult e) { last_eval_ = std::move(e); }
  void SetCheckpointed(int64_t updates) { last_checkpoint_updates_ = updates; }
  int64_t last_checkpoint_updates() const { return last_checkpoint_updates_; }
  // Whether the slow-down flag last published differs from the limiter's now.
  bool SlowDownChanged() const;
  uint64_t TransitionsReceived() const;
  // The env steps per second each actor heard from should hold (0: at will): the limiter's
  // paced insert rate at the sampling rate of the last 10 s, shared among `actors_alive`.
  double ActorPace(int actors_alive) const;

 private:
  struct ActorFigures {
    double mean_return = 0, success_rate = 0, collision_rate = 0;
    uint64_t episodes = 0, critical_area_episodes = 0;
    double env_steps_per_s = 0, env_steps_per_s_avg = 0, throttled_share = 0;
  };

  const Sources s_;
  const LearnerIdentity id_;
  const StatusSink publish_;
  const ActorStatusSource take_actor_status_;
  std::map<uint32_t, ActorFigures> actor_figures_;
  std::map<uint32_t, bool> actor_alive_;  // as last reported, to log joins and departures
  std::optional<EvalResult> last_eval_;
  WindowedRate updates_rate_, transitions_rate_, sampled_rate_;
  bool slow_down_sent_ = false;          // in the last LearnerStatus
  int64_t last_checkpoint_updates_ = 0;  // of the newest checkpoint written
};

}  // namespace flotilla::learner
