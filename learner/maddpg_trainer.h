#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "common/atomic_file.h"
#include "common/policy_codec.h"
#include "common/status.h"
#include "learner/replay_table.h"

namespace flotilla::learner {

// MADDPG hyperparameters. Sources: the seed paper (critic 64-52-30, ReLU, Adam, soft target
// updates) and Lowe et al. 2017's MADDPG defaults where the paper gives no number.
struct TrainerConfig {
  bool centralised = true;  // MADDPG; false = independent DDPG learners (the paper's baseline)
  double gamma = 0.95;      // discount (Lowe et al.)
  double tau = 0.01;        // soft target update rate (Lowe et al.)
  double actor_lr = 1e-3;   // Adam (Lowe et al. use 1e-2 with batch 1024)
  double critic_lr = 1e-3;  // Adam
  double grad_clip = 0.5;   // max gradient norm per network (Lowe et al.)
  double action_l2 = 1e-3;  // weight of the mean squared (tanh) action in the actor loss
  int batch_size = 1024;
  // Workers that each take a share of the batch (their gradients are summed), each with
  // one torch and one OpenBLAS thread: more threads per op oversubscribe a small machine.
  int threads = 1;
  std::vector<int64_t> actor_hidden = {64, 64};
  std::vector<int64_t> critic_hidden = {64, 52, 30};  // the paper
};

struct UpdateStats {
  double critic_loss = 0;  // mean over agents
  double actor_loss = 0;   // mean over agents
  double lag_mean = 0;     // of (current version - version that produced the sample)
  uint64_t lag_max = 0;
};

// K decentralised actors and K critics (each centralised: all observations and actions;
// or, for DDPG, its own only), with target networks and Adam. The K agents' networks are
// stacked (learner/networks.h), so each layer of all agents is one batched matmul. Data
// path of Update(): ReplayTable.Sample -> preallocated tensors -> per worker, on its rows:
// target actions -> TD targets -> critic gradients ; summed, clipped per agent, Adam step
// -> per worker: actor gradients through the updated critics ; the same -> soft target
// updates.
class MaddpgTrainer {
 public:
  MaddpgTrainer(const TrainerConfig& config, const ReplayShape& shape, uint64_t seed);
  ~MaddpgTrainer();
  MaddpgTrainer(const MaddpgTrainer&) = delete;
  MaddpgTrainer& operator=(const MaddpgTrainer&) = delete;

  // One update of every agent from one sampled batch. `version` is the current policy
  // version, for the policy lag of the sampled data.
  UpdateStats Update(ReplayTable& table, uint64_t version);
  // The actors as plain arrays, for PolicyWeights and export.
  PolicyParams Policy() const;
  // Deterministic actions of all agents for obs [n][K][obs_dim] (tests, evaluation).
  std::vector<float> Act(const std::vector<float>& obs, int n) const;
  int64_t updates() const;

  // Writes networks, target networks, Adam states and the update count to `path`
  // atomically. Errors name the file.
  // `digest`, when given, receives the written file's size and checksum.
  Status Save(const std::string& path, FileDigest* digest = nullptr) const;
  // Restores what Save() wrote. A missing, corrupt or mismatched file (other sizes) is
  // refused with a message naming it, and the trainer is left exactly as it was.
  // weights_only: the networks and target networks only, with fresh Adam states and the
  // update count at 0 (a warm start on another task of the same shapes).
  Status Load(const std::string& path, bool weights_only = false);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  uint64_t seed_;
};

}  // namespace flotilla::learner
