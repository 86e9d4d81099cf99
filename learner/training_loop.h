#pragma once

#include <chrono>
#include <cstdint>
#include <functional>

#include "common/policy_params.h"
#include "common/status.h"
#include "learner/rate_limiter.h"
#include "learner/replay_table.h"
#include "learner/trainer.h"
#include "learner/update_loop.h"

namespace flotilla::learner {

// The learner's core, apart from transport, logging, evaluation and checkpoints: wait until
// the rate limiter allows a sample, sample and update, and every publish_every updates
// publish the actors as version = update count. Data path of Step(): RateLimiter.AwaitSample
// -> ReplayTrainer.Update(ReplayTable) -> RateLimiter.Sampled -> PublishPolicy. Its parts
// come in through the constructor and must outlive it; it runs on one thread.
class TrainingLoop : public UpdateLoop {
 public:
  struct Parts {
    ReplayTable* replay;
    RateLimiter* limiter;
    ReplayTrainer* trainer;
    PublishPolicy publish;
  };

  // `version`: the policy version in force (a resumed run's).
  TrainingLoop(Parts parts, int publish_every, uint64_t version);

  // Waits up to `timeout` for the limiter; true if an update ran. A failed publish is the
  // error; the update it followed stands.
  Result<bool> Step(std::chrono::milliseconds timeout) override;
  // Publishes the current actors as version = update count (at start and at the end).
  Status PublishNow() override;

  int64_t updates() const override { return parts_.trainer->updates(); }
  uint64_t version() const override { return version_; }
  const UpdateStats& last_stats() const override { return stats_; }

 private:
  Parts parts_;
  const int publish_every_;
  uint64_t version_;
  UpdateStats stats_;
};

}  // namespace flotilla::learner
