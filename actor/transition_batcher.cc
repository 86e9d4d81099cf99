#include "actor/transition_batcher.h"

#include <algorithm>

namespace flotilla::actor {

TransitionBatcher::TransitionBatcher(const EnvSpec& shape, uint32_t per_batch, uint32_t num_envs)
    : shape_(shape), per_batch_(std::max(1u, per_batch)), num_envs_(num_envs) {
  Open();
}

void TransitionBatcher::Open() {
  open_ = dds::OwnedBatch();
  const size_t k = shape_.num_agents;
  open_.obs.reserve(per_batch_ * k * shape_.obs_dim);
  open_.next_obs.reserve(per_batch_ * k * shape_.obs_dim);
  open_.actions.reserve(per_batch_ * k * shape_.action_dim);
  open_.rewards.reserve(per_batch_ * k);
  open_.terminal.reserve(per_batch_ * k);
  open_.truncated.reserve(per_batch_ * k);
}

bool TransitionBatcher::Add(const float* obs, const float* actions, const float* rewards,
                            const float* next_obs, bool terminal, bool truncated,
                            uint64_t policy_version) {
  const size_t k = shape_.num_agents;
  if (open_.count == 0) {
    open_.policy_version = policy_version;
    open_.num_envs = num_envs_;
    open_.first_env = next_env_;
  }
  if (num_envs_ > 0) next_env_ = (next_env_ + 1) % num_envs_;
  open_.obs.insert(open_.obs.end(), obs, obs + k * shape_.obs_dim);
  open_.next_obs.insert(open_.next_obs.end(), next_obs, next_obs + k * shape_.obs_dim);
  open_.actions.insert(open_.actions.end(), actions, actions + k * shape_.action_dim);
  open_.rewards.insert(open_.rewards.end(), rewards, rewards + k);
  open_.terminal.insert(open_.terminal.end(), k, terminal ? 1 : 0);
  open_.truncated.insert(open_.truncated.end(), k, truncated ? 1 : 0);
  ++open_.count;
  return full();
}

dds::OwnedBatch TransitionBatcher::Take() {
  dds::OwnedBatch out = std::move(open_);
  out.ElideNextObs();
  out.Seal();
  Open();
  return out;
}

}  // namespace flotilla::actor
