#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "common/dds/domain.h"
#include "common/experiment.h"
#include "learner/best_policy.h"
#include "learner/checkpoint.h"
#include "learner/durable_ingest.h"
#include "learner/episode_assembler.h"
#include "learner/evaluator.h"
#include "learner/gradient_reducer.h"
#include "learner/learner_io.h"
#include "learner/learner_reporter.h"
#include "learner/progress.h"
#include "learner/rate_limiter.h"
#include "learner/replay_table.h"
#include "learner/trainer.h"
#include "learner/update_loop.h"
#include "learner/vote_carrier.h"
#include "policy/policy_file.h"
#include "sim/scenario.h"

namespace flotilla::learner {

// What one learner process is asked to do (flags, not experiment settings).
struct LearnerOptions {
  std::string run;
  std::string run_dir;
  int64_t max_updates = 0;  // 0 = until stopped
  double max_minutes = 0;   // 0 = no limit (this process's time)
  bool resume = false;      // continue from RUN_DIR/checkpoint
  // Warm start: another run's folder whose checkpoint's networks this run starts from
  // (same shapes; fresh optimiser, replay and counters).
  std::string init_from;
  // This life's id, sent with every PolicyWeights version (the main draws it at start).
  uint64_t incarnation = 0;
  std::string host;  // reported in LearnerStatus
  // Where this process stands in its data-parallel group (the builder sets them from it).
  int rank = 0;
  int world_size = 1;
};

// The parts of a learner: made from the experiment by Learner::Create (learner_builder.cc),
// or by a test. The checkpoint is restored into them already (trainer, replay table,
// limiter, `before`, the durable ingest's journal).
struct LearnerParts {
  // In a group, the MADDPG/DDPG trainer's reducer (first, so it outlives the trainer).
  std::unique_ptr<VoteCarrier> votes;
  std::unique_ptr<ReplayTable> replay;         // MADDPG/DDPG
  std::unique_ptr<RateLimiter> limiter;        // MADDPG/DDPG
  std::unique_ptr<EpisodeAssembler> episodes;  // REINFORCE
  std::unique_ptr<Trainer> trainer;
  std::unique_ptr<UpdateLoop> loop;  // publishes through io.publish_policy
  std::unique_ptr<Checkpointer> checkpoints;
  std::unique_ptr<DurableIngest> durable;  // io.batches' sink
  std::unique_ptr<Evaluator> evaluator;    // none on ranks > 0 of a group
  std::optional<BestPolicy> best;          // RUN_DIR/best_policy.pb (with the evaluator)
  std::unique_ptr<CsvLogger> metrics;
  RunCounters before;  // what the run did before this process resumed it (zeros if fresh)
  LearnerIo io;
};

// The learner process's loop over its parts. Data path, MADDPG/DDPG: the ingest (io.batches)
// -> DurableIngest (journal, then ReplayTable + RateLimiter inserts); on the training thread
// an UpdateLoop (TrainingLoop: sample, update, publish PolicyWeights). REINFORCE: the ingest
// -> EpisodeAssembler; an OnPolicyLoop (complete episodes of the current version, update,
// publish). Around either: once a second a LearnerStatus and a progress record
// (LearnerReporter), every metrics period a metrics.csv row, every eval_every updates a
// policy.pb and a request to the Evaluator (its own thread; the best version evaluated goes
// to best_policy.pb), every checkpoint_every updates, on stop and at the end a checkpoint
// (Checkpointer) and policy.pb. With a journal, LearnerStatus acknowledges only what the
// journal holds: a learner killed and resumed has every batch it acknowledged.
class Learner {
 public:
  // Builds the parts from the experiment over `domain` (learner_builder.cc). `progress`
  // receives the console/--json records and must outlive the Learner, as must `validation`
  // when given (the scenario evaluations run on instead of `scenario`) and `group`, this
  // process's data-parallel group of learner.replicas ranks when there are more than one:
  // each rank trains on its shard, rank 0 alone publishes weights, evaluates and writes
  // RUN_DIR's policy files, and rank r > 0 keeps its checkpoint in RUN_DIR/rank-r.
  static Result<std::unique_ptr<Learner>> Create(
      const dds::Domain& domain, const sim::ScenarioConfig& scenario,
      const ExperimentConfig& experiment, const LearnerOptions& options, ProgressLogger* progress,
      const sim::ScenarioConfig* validation = nullptr, GradientReducer* group = nullptr);
  // `scenario` and `progress` must outlive the Learner.
  Learner(const sim::ScenarioConfig& scenario, const ExperimentConfig& experiment,
          const LearnerOptions& options, ProgressLogger* progress, LearnerParts parts);
  // Trains until `stop`, max_updates or max_minutes; writes the final policy and summary.
  Status Run(const std::atomic<bool>& stop);
  // Stops the ingest before any part it writes goes away.
  ~Learner();
  Learner(const Learner&) = delete;
  Learner& operator=(const Learner&) = delete;

 private:
  policy::PolicyMeta Meta() const;
  Status ExportPolicy(const PolicyParams& params);
  // Takes a finished evaluation: the newest (for the records) and maybe the best.
  Status TakeEval(EvalResult e);
  // Checkpoint + policy.pb; `wall_s` is this process's training time so far.
  Status Checkpoint(double wall_s);
  // Every checkpoint_every updates: a failure costs this checkpoint, not the run.
  void PeriodicCheckpoint(double wall_s, int64_t* checkpointed_at);

  const sim::ScenarioConfig& scenario_;
  const ExperimentConfig experiment_;
  const LearnerOptions options_;
  ProgressLogger* progress_;
  LearnerParts parts_;
  LearnerReporter reporter_;
};

}  // namespace flotilla::learner
