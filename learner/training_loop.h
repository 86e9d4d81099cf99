#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include "common/policy_params.h"
#include "common/status.h"
#include "learner/gradient_reducer.h"
#include "learner/rate_limiter.h"
#include "learner/replay_table.h"
#include "learner/trainer.h"
#include "learner/update_loop.h"
#include "learner/vote_carrier.h"

namespace flotilla::learner {

// The learner's core, apart from transport, logging, evaluation and checkpoints: wait until
// the rate limiter allows a sample, sample and update, and every publish_every updates
// publish the actors as version = update count. Data path of Step(): RateLimiter.AwaitSample
// -> ReplayTrainer.Update(ReplayTable) -> RateLimiter.Sampled -> PublishPolicy. Its parts
// come in through the constructor and must outlive it; it runs on one thread. In a
// data-parallel group every rank's loop updates in lockstep: the ranks sum their votes (not
// ready to sample, stop asked), so all update or none, and all stop at the same update; every
// check_every updates they prove they hold the same actors. The votes on the next update
// travel in this update's gradient all-reduces (VoteCarrier); a call of their own, which
// waits for the limiter, is made only when some rank could not sample next. Before the
// first update, ranks that resumed from checkpoints of different updates take rank 0's
// networks and optimiser state (their replay shards and journals stay their own).
class TrainingLoop : public UpdateLoop {
 public:
  struct Parts {
    ReplayTable* replay;
    RateLimiter* limiter;
    ReplayTrainer* trainer;
    PublishPolicy publish;
    GradientReducer* group = nullptr;  // the trainer's data-parallel group, or none
    int64_t check_every = 1000;        // updates between the group's agreement checks
    // Scratch file for the trainer's state when ranks resumed at different updates (a rank
    // killed while the others finished a checkpoint): they take rank 0's, through it.
    std::string align_file = {};
    // The run's last update (0: none), which a group agrees to stop at during it.
    int64_t stop_at = 0;
    // The trainer's reducer when it wraps `group`, to carry the votes; none: a vote call
    // before every update.
    VoteCarrier* votes = nullptr;
  };

  // `version`: the policy version in force (a resumed run's).
  TrainingLoop(Parts parts, int publish_every, uint64_t version);

  // Waits up to `timeout` for the limiter; true if an update ran. A failed publish is the
  // error; the update it followed stands.
  Result<bool> Step(std::chrono::milliseconds timeout) override;
  // Publishes the current actors as version = update count (at start and at the end).
  Status PublishNow() override;
  bool stopped() const override {
    return parts_.group == nullptr ? stop_requested_ : group_stopped_;
  }

  int64_t updates() const override { return parts_.trainer->updates(); }
  uint64_t version() const override { return version_; }
  const UpdateStats& last_stats() const override { return stats_; }

 private:
  Status AlignWithRankZero();
  // One rank's votes (not ready to sample, stop asked), and what their sums over the ranks
  // decide: true if every rank can update; a stop asked by any sets group_stopped_.
  static VoteCarrier::Votes Ballot(bool ready, bool stop);
  bool Tally(const VoteCarrier::Votes& sums);
  // The group's explicit vote: whether every rank is `ready` and none asked to stop.
  Result<bool> VoteNow(bool ready);
  // The votes this update's all-reduces carried, for the next Step.
  void TakeCarriedVotes();

  Parts parts_;
  const int publish_every_;
  uint64_t version_;
  UpdateStats stats_;
  bool group_stopped_ = false;  // the group agreed to stop
  bool checked_start_ = false;  // the ranks agreed before their first update here
  bool agreed_next_ = false;    // every rank voted, during the last update, to take the next
};

}  // namespace flotilla::learner
