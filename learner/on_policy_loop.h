#pragma once

#include <chrono>
#include <cstdint>

#include "learner/episode_assembler.h"
#include "learner/reinforce_trainer.h"
#include "learner/update_loop.h"

namespace flotilla::learner {

// REINFORCE's loop: take complete episodes of the current version from the assembler,
// update once, publish the new version at once (every update: the data of the old one is
// stale from then on). Data path of Step(): EpisodeAssembler.Take -> ReinforceTrainer.Update
// -> EpisodeAssembler.SetVersion -> PublishPolicy.
class OnPolicyLoop : public UpdateLoop {
 public:
  OnPolicyLoop(EpisodeAssembler* episodes, ReinforceTrainer* trainer, PublishPolicy publish,
               int episodes_per_update, uint64_t version);
  Result<bool> Step(std::chrono::milliseconds timeout) override;
  Status PublishNow() override;
  int64_t updates() const override { return trainer_->updates(); }
  uint64_t version() const override { return version_; }
  const UpdateStats& last_stats() const override { return stats_; }

 private:
  EpisodeAssembler* episodes_;
  ReinforceTrainer* trainer_;
  PublishPolicy publish_;
  const int episodes_per_update_;
  uint64_t version_;
  UpdateStats stats_;
};

}  // namespace flotilla::learner
