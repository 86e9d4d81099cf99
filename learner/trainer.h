#pragma once

#include <cstdint>
#include <string>

#include "common/policy_params.h"
#include "common/status.h"
#include "learner/saveable.h"
#include "learner/update_loop.h"

namespace flotilla::learner {

// What the learner needs of a learning algorithm's networks, whichever it is (MADDPG/DDPG
// or REINFORCE): the actors to publish and export, the update count, and the file that
// checkpoints and warm starts read.
class Trainer : public Saveable {
 public:
  // The actors as plain arrays, for PolicyWeights and policy.pb.
  virtual PolicyParams Policy() const = 0;
  // The target (Polyak-averaged) actors as plain arrays, where the trainer exports them
  // (RUN_DIR/target_policy.pb beside policy.pb); empty otherwise.
  virtual PolicyParams TargetPolicy() const { return {}; }
  // A slower average of the actors (trainer.average_tau), exported as
  // RUN_DIR/average_policy.pb; empty where the trainer keeps none.
  virtual PolicyParams AveragePolicy() const { return {}; }
  virtual int64_t updates() const = 0;
  // Restores what Save() wrote, or leaves the trainer as it was and says why not.
  // weights_only: the networks only, with fresh optimiser states and 0 updates.
  virtual Status Load(const std::string& path, bool weights_only) = 0;
  Status Restore(const std::string& path) override { return Load(path, false); }
};

class ReplayTable;

// An off-policy trainer: each update learns from one batch it samples from the replay table
// (MADDPG/DDPG with one network per agent, or with one shared actor and pooled critic).
class ReplayTrainer : public Trainer {
 public:
  // `version` is the current policy version, for the policy lag of the sampled data.
  virtual UpdateStats Update(ReplayTable& table, uint64_t version) = 0;
};

}  // namespace flotilla::learner
