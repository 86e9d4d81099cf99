#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "common/atomic_file.h"
#include "common/env_spec.h"
#include "common/experiment.h"
#include "common/policy_params.h"
#include "common/status.h"
#include "learner/gradient_reducer.h"
#include "learner/replay_table.h"
#include "learner/trainer.h"
#include "learner/update_loop.h"

namespace flotilla::learner {

// K decentralised actors and K critics (each centralised: all observations and actions;
// or, for DDPG, its own only), with target networks and Adam. The K agents' networks are
// stacked (learner/networks.h), so each layer of all agents is one batched matmul. Data
// path of Update(): ReplayTable.Sample -> preallocated tensors -> per worker, on its rows:
// target actions -> TD targets -> critic gradients ; summed, clipped per agent, Adam step
// -> per worker: actor gradients through the updated critics ; the same -> soft target
// updates. In a data-parallel group each rank samples batch_size rows of its own shard and
// the gradients are summed over the ranks (GradientReducer) before the Adam step.
class MaddpgTrainer : public ReplayTrainer {
 public:
  // Settings as learner.trainer (idl/experiment.proto); networks start from settings.seed.
  // `group`, when given, must outlive the trainer; settings.batch_size is then one rank's
  // share of the update's rows.
  MaddpgTrainer(const TrainerSettings& settings, const EnvSpec& spec,
                GradientReducer* group = nullptr);
  ~MaddpgTrainer() override;
  MaddpgTrainer(const MaddpgTrainer&) = delete;
  MaddpgTrainer& operator=(const MaddpgTrainer&) = delete;

  // One update of every agent from one sampled batch. `version` is the current policy
  // version, for the policy lag of the sampled data.
  UpdateStats Update(ReplayTable& table, uint64_t version) override;
  // The actors as plain arrays, for PolicyWeights and export.
  PolicyParams Policy() const override;
  // Deterministic actions of all agents for obs [n][K][obs_dim] (tests, evaluation).
  std::vector<float> Act(const std::vector<float>& obs, int n) const;
  int64_t updates() const override;

  // Writes networks, target networks, Adam states and the update count to `path`
  // atomically. Errors name the file. `digest`, when given, receives the file's digest.
  Status Save(const std::string& path, FileDigest* digest) const override;
  Status Save(const std::string& path) const { return Save(path, nullptr); }
  // Restores what Save() wrote. A missing, corrupt or mismatched file (other sizes) is
  // refused with a message naming it, and the trainer is left exactly as it was.
  // weights_only: the networks and target networks only, with fresh Adam states and the
  // update count at 0 (a warm start on another task of the same shapes).
  Status Load(const std::string& path, bool weights_only) override;
  Status Load(const std::string& path) { return Load(path, false); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flotilla::learner
