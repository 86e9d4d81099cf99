#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "common/dds/actor_status.h"
#include "common/dds/domain.h"
#include "common/dds/learner_status.h"
#include "common/dds/transition_ingest.h"
#include "common/dds/weights_publisher.h"
#include "common/experiment.h"
#include "learner/best_policy.h"
#include "learner/checkpoint.h"
#include "learner/episode_assembler.h"
#include "learner/evaluator.h"
#include "learner/ingest_journal.h"
#include "learner/maddpg_trainer.h"
#include "learner/progress.h"
#include "learner/rate_limiter.h"
#include "learner/replay_table.h"
#include "learner/training_loop.h"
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
};

// The learner process, assembled from its roles. Data path, MADDPG/DDPG: TransitionIngest
// (DDS) -> ReplayTable (+ RateLimiter inserts); on the training thread a TrainingLoop
// (sample, update, publish PolicyWeights). REINFORCE: TransitionIngest -> EpisodeAssembler;
// on the training thread an OnPolicyLoop (complete episodes of the current version, update,
// publish). Around either: once a second a LearnerStatus and a
// progress record (console or --json), every metrics period a metrics.csv row, every
// eval_every updates a policy.pb and a request to the Evaluator (its own thread, held-out
// seeds; the best version evaluated goes to best_policy.pb, BestPolicy), every checkpoint_every
// updates, on SIGTERM and at the end a checkpoint of the trainer and replay table (Checkpointer)
// and policy.pb. With the replay table checkpointed, every accepted batch is also appended to the
// ingest journal (IngestJournal) before its ledger entry, and LearnerStatus acknowledges only what
// the journal holds: a learner killed and resumed has every batch it acknowledged (checkpoint +
// journal), and the actors write the rest again.
class Learner {
 public:
  // `progress` receives the console/--json records and must outlive the Learner, as must
  // `validation` when given: the scenario evaluations run on instead of `scenario`
  // (learner.validation_scenario_file).
  static Result<std::unique_ptr<Learner>> Create(const dds::Domain& domain,
                                                 const sim::ScenarioConfig& scenario,
                                                 const ExperimentConfig& experiment,
                                                 const LearnerOptions& options,
                                                 ProgressLogger* progress,
                                                 const sim::ScenarioConfig* validation = nullptr);
  // Trains until `stop`, max_updates or max_minutes; writes the final policy and summary.
  Status Run(const std::atomic<bool>& stop);
  // Stops the ingest thread before any member it writes goes away.
  ~Learner();
  Learner(const Learner&) = delete;
  Learner& operator=(const Learner&) = delete;

 private:
  Learner(const sim::ScenarioConfig& scenario, const ExperimentConfig& experiment,
          const LearnerOptions& options, ProgressLogger* progress);
  Status StartFrom();
  // Resumed: the batches the journal holds after the checkpoint, into the replay table and
  // `ledger`.
  Status ReplayJournal(dds::SequenceTracker* ledger);
  // A validated batch into the replay table and the rate limiter's count (MADDPG/DDPG).
  void InsertIntoReplay(const flotilla_msg_TransitionBatch& b);
  bool journaling() const { return replay_ != nullptr && experiment_.learner.checkpoint_replay; }
  policy::PolicyMeta Meta() const;
  Status ExportPolicy(const PolicyParams& params);
  // Takes a finished evaluation: the newest (for the records) and maybe the best.
  Status TakeEval(EvalResult e);
  // Checkpoint + policy.pb; `wall_s` is this process's training time so far.
  Status Checkpoint(double wall_s);
  Status WriteCheckpoint(double wall_s);
  uint64_t TransitionsReceived() const;
  // A record of the run's state now, for every output.
  ProgressRecord Record(const std::string& event, double wall_s) const;
  void ReadActorStatus();
  // Logs an actor whose data starts to arrive, stops (gone) or comes back.
  void ReportActorPresence(const std::vector<ProgressRecord::ActorIngest>& actors);
  void PublishStatus();

  const sim::ScenarioConfig& scenario_;
  const ExperimentConfig experiment_;
  const LearnerOptions options_;
  ProgressLogger* progress_;
  // MADDPG/DDPG: replay_ and limiter_; REINFORCE: episodes_.
  std::unique_ptr<ReplayTable> replay_;
  std::unique_ptr<RateLimiter> limiter_;
  std::unique_ptr<EpisodeAssembler> episodes_;
  std::unique_ptr<Trainer> trainer_;
  std::unique_ptr<Checkpointer> checkpoints_;
  std::unique_ptr<dds::WeightsPublisher> weights_;
  std::unique_ptr<UpdateLoop> loop_;
  std::unique_ptr<Evaluator> evaluator_;
  std::unique_ptr<CsvLogger> metrics_;
  std::unique_ptr<dds::LearnerStatusWriter> status_writer_;
  std::unique_ptr<dds::ActorStatusReader> actor_status_;
  // The recent episode figures each actor reported (training thread only).
  struct ActorFigures {
    double mean_return = 0, success_rate = 0, collision_rate = 0;
    uint64_t episodes = 0, critical_area_episodes = 0;
  };
  std::map<uint32_t, ActorFigures> actor_figures_;
  // The journal of batches since the newest checkpoint (journaling() only), the ledger and
  // journal name the checkpoint holds, and whether an append failed (acknowledgements stop:
  // the actors then keep their batches).
  std::unique_ptr<IngestJournal> journal_;
  IngestState ingest_state_;
  std::atomic<bool> journal_failed_{false};
  std::optional<EvalResult> last_eval_;
  std::optional<BestPolicy> best_;  // RUN_DIR/best_policy.pb
  double updates_per_s_ = 0, transitions_per_s_ = 0;
  bool slow_down_sent_ = false;           // in the last LearnerStatus
  int64_t last_checkpoint_updates_ = 0;   // of the newest checkpoint written (LearnerStatus)
  std::map<uint32_t, bool> actor_alive_;  // as last reported, to log joins and departures
  // What the run did before this process resumed it (zeros for a fresh run).
  RunCounters before_;
  // InsertIntoReplay's rebuilt next_obs: the journal replay and the ingest never overlap.
  std::vector<float> next_obs_scratch_;
  // Last, and stopped first by ~Learner: its thread writes into the members above (the replay
  // table, the journal, next_obs_scratch_) until it is joined.
  std::unique_ptr<dds::TransitionIngest> ingest_;
};

}  // namespace flotilla::learner
