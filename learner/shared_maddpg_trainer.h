#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/env_spec.h"
#include "common/experiment.h"
#include "common/policy_params.h"
#include "common/status.h"
#include "learner/gradient_reducer.h"
#include "learner/replay_table.h"
#include "learner/trainer.h"

namespace flotilla::learner {

// MADDPG for a fleet of any size (policy.shared): one actor network (an MLP, or set-based with
// policy.attention) acts for every USV, and
// one centralised critic serves every agent without a fixed agent count. The critic of agent
// i reads its own (o_i, a_i) through one encoder and the mean over the other agents of a
// second encoder of (o_j, a_j), then a head MLP: Q_i = head(e_s(o_i, a_i), mean_j e_o(o_j, a_j)).
// The mean makes it invariant to the others' order and defined for any K. Rows padded beyond
// a scenario's K (agent_slots) have observation feature 0 = 0; they are left out of the mean
// and of every loss, so transitions of fleets of different K share one replay table.
// With centralised false the pool is 0 (independent DDPG with the shared actor). The TD3
// options (twin_critics, target_noise, policy_delay) make it MATD3: two critics fitted to the
// smaller of their targets, smoothed target actions, and a delayed actor and target update.
// Data path of Update(): ReplayTable.Sample -> tensors [B][K][...] -> target actions and TD
// targets -> critic loss, clipped Adam step -> actor loss through the critic with each agent's
// own action replaced by the actor's, clipped Adam step -> soft target updates. Autograd does
// the gradients (the per-agent trainer's hand-written passes assume a fixed K); settings.threads
// workers each take a share of the batch, their gradients summed in worker order; in a
// data-parallel group each rank samples batch_size rows of its own shard and the gradients
// are summed over the ranks (GradientReducer) before each Adam step.
class SharedMaddpgTrainer : public ReplayTrainer {
 public:
  // Settings as learner.trainer (idl/experiment.proto); critic_hidden's first width is the
  // encoders', the rest the head's. Networks start from settings.seed. With
  // settings.attention > 0 the actor is set-based over `entities` (policy.attention), which
  // must then be non-empty. `entities` is the SLOTS row's layout (sim::MakeEntityLayout):
  // given, a row whose feature 0 is 0 is padding; empty (other observations), every row is a
  // USV. `group`, when given, must outlive the trainer.
  SharedMaddpgTrainer(const TrainerSettings& settings, const EnvSpec& spec,
                      const EntityLayout& entities = {}, GradientReducer* group = nullptr);
  ~SharedMaddpgTrainer() override;
  SharedMaddpgTrainer(const SharedMaddpgTrainer&) = delete;
  SharedMaddpgTrainer& operator=(const SharedMaddpgTrainer&) = delete;

  UpdateStats Update(ReplayTable& table, uint64_t version) override;
  // The one shared actor (PolicyParams with one network).
  PolicyParams Policy() const override;
  // Its target network, the Polyak average of its past versions.
  PolicyParams TargetPolicy() const override;
  // With settings.average_tau > 0 a slower Polyak average of the actor, which no update
  // reads; empty otherwise.
  PolicyParams AveragePolicy() const override;
  // Deterministic actions for obs [n][rows][obs_dim], any number of rows (tests).
  std::vector<float> Act(const std::vector<float>& obs, int n, int rows) const;
  // Q of every agent for obs [n][rows][obs_dim] and actions [n][rows][action_dim] (tests):
  // [n][rows], 0 for padded rows.
  std::vector<float> Q(const std::vector<float>& obs, const std::vector<float>& actions, int n,
                       int rows) const;
  int64_t updates() const override;

  Status Save(const std::string& path, FileDigest* digest) const override;
  // A missing, corrupt or mismatched file is refused with a message naming it, and the
  // trainer is left as it was. weights_only: networks only, fresh Adam, 0 updates.
  Status Load(const std::string& path, bool weights_only) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flotilla::learner
