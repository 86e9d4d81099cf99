#pragma once

#include <atomic>
#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "common/dds.h"
#include "common/dds_topics.h"
#include "common/experiment.h"
#include "common/transition_ingest.h"
#include "common/weights_publisher.h"
#include "learner/checkpoint.h"
#include "learner/maddpg_trainer.h"
#include "learner/rate_limiter.h"
#include "learner/replay_table.h"
#include "sim/scenario.h"

namespace flotilla::learner {

struct LearnerOptions {
  std::string run;
  std::string run_dir;
  int64_t max_updates = 0;  // 0 = until stopped
  double max_minutes = 0;   // 0 = no limit (this process's time)
  bool json = false;
  bool resume = false;  // continue from RUN_DIR/checkpoint
  // Warm start: another run's folder whose checkpoint's networks this run starts from
  // (same shapes; fresh optimiser, replay and counters).
  std::string init_from;
};

// The learner process. Data path: TransitionIngest (DDS) -> ReplayTable (+ RateLimiter
// inserts) ; trainer thread: RateLimiter.AwaitSample -> MaddpgTrainer.Update -> every
// publish_every updates a PolicyWeights version (= update count) ; once a second a
// LearnerStatus ; every eval_every updates a deterministic evaluation and RUN_DIR/policy.pb ;
// every metrics period a row of RUN_DIR/metrics.csv ; every checkpoint_every updates, on
// SIGTERM and at the end a checkpoint in RUN_DIR/checkpoint and RUN_DIR/policy.pb.
class Learner {
 public:
  static Result<std::unique_ptr<Learner>> Create(const dds::Domain& domain,
                                                 const sim::ScenarioConfig& scenario,
                                                 const ExperimentConfig& experiment,
                                                 const LearnerOptions& options);
  // Trains until `stop`, max_updates or max_minutes; writes the final policy and summary.
  Status Run(const std::atomic<bool>& stop);

 private:
  Learner(const sim::ScenarioConfig& scenario, const ExperimentConfig& experiment,
          const LearnerOptions& options);
  struct Eval {
    double success_rate = -1, usv_collision_rate = -1, mean_return = 0;
  };
  Eval Evaluate();
  Status Publish();
  Status ExportPolicy();
  // Checkpoint + policy.pb; `wall_s` is this process's training time so far.
  Status Checkpoint(double wall_s);
  Status Resume(const TrainerConfig& trainer);
  uint64_t TransitionsReceived() const;
  void WriteMetrics(double wall_s, double updates_per_s, double transitions_per_s,
                    const UpdateStats& s, const Eval& e);
  void PublishStatus(double updates_per_s, double transitions_per_s);
  void Report(const std::string& event, double wall_s, double updates_per_s,
              double transitions_per_s, const UpdateStats& s, const Eval& e);

  const sim::ScenarioConfig& scenario_;
  const ExperimentConfig experiment_;
  const LearnerOptions options_;
  ReplayShape shape_;
  std::unique_ptr<ReplayTable> replay_;
  std::unique_ptr<RateLimiter> limiter_;
  std::unique_ptr<MaddpgTrainer> trainer_;
  std::unique_ptr<Checkpointer> checkpoints_;
  std::unique_ptr<WeightsPublisher> weights_;
  // Recent episode figures the actors report, averaged over the actors heard from.
  struct ActorFigures {
    double mean_return = 0, success_rate = 0, collision_rate = 0;
    int actors = 0;
  };
  ActorFigures ReadActorStatus();

  dds::Endpoint status_writer_;
  dds::Endpoint actor_status_reader_;
  std::map<uint32_t, ActorFigures> actor_figures_;  // learner thread only
  std::unique_ptr<TransitionIngest> ingest_;        // last: it feeds the members above
  std::ofstream metrics_;
  uint64_t version_ = 0;
  bool slow_down_sent_ = false;  // in the last LearnerStatus
  // What the run did before this process resumed it.
  uint64_t transitions_before_ = 0;
  double training_s_before_ = 0;
};

}  // namespace flotilla::learner
