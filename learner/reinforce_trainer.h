#pragma once

#include <memory>
#include <string>

#include "common/env_spec.h"
#include "common/experiment.h"
#include "learner/episode_assembler.h"
#include "learner/trainer.h"
#include "learner/update_loop.h"

namespace flotilla::learner {

// REINFORCE for K agents with decentralised Gaussian actors: agent i acts a ~ N(mu_i(o_i),
// sigma^2) with mu_i the same network shape MADDPG's actors have (so the actors run it
// unchanged and add the noise) and sigma the actors' fixed exploration sigma. Each agent has
// a value network V_i(o_i) as its baseline. Data path of Update(): EpisodeBatch ->
// advantages G - V (normalised per agent) -> policy gradient of sum log N(a; mu, sigma) *
// advantage, clipped per agent, Adam ; value regression on G, Adam.
class ReinforceTrainer : public Trainer {
 public:
  ReinforceTrainer(const TrainerSettings& settings, const EnvSpec& spec);
  ~ReinforceTrainer() override;
  ReinforceTrainer(const ReinforceTrainer&) = delete;
  ReinforceTrainer& operator=(const ReinforceTrainer&) = delete;

  UpdateStats Update(const EpisodeBatch& batch);
  PolicyParams Policy() const override;
  int64_t updates() const override;
  Status Save(const std::string& path, FileDigest* digest) const override;
  // A MADDPG checkpoint's actors serve as a warm start too (weights_only; no value net).
  Status Load(const std::string& path, bool weights_only) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flotilla::learner
