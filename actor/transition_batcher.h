#pragma once

#include <cstdint>
#include <vector>

#include "common/dds/transition_codec.h"
#include "common/env_spec.h"

namespace flotilla::actor {

// Collects single transitions (all K agents of one env step) into batches of `per_batch`.
// A batch holds one policy version only: a new version closes the open batch early. With
// `num_envs`, the caller adds the envs' transitions in order, env 0 to num_envs - 1 each
// step, and every batch says which env its first transition came from.
class TransitionBatcher {
 public:
  TransitionBatcher(const EnvSpec& shape, uint32_t per_batch, uint32_t num_envs = 0);

  // Rows are K * obs_dim (obs, next_obs), K * action_dim (actions), K (rewards).
  // Returns true when the open batch became full (take it with Take()).
  bool Add(const float* obs, const float* actions, const float* rewards, const float* next_obs,
           bool terminal, bool truncated, uint64_t policy_version);
  bool full() const { return open_.count == per_batch_; }
  bool empty() const { return open_.count == 0; }
  // The open batch (full or partial), leaving a fresh one open.
  dds::OwnedBatch Take();
  // A batch is waiting to close because the version changed (take it before adding).
  bool must_close(uint64_t policy_version) const {
    return open_.count > 0 && open_.policy_version != policy_version;
  }
  uint32_t per_batch() const { return per_batch_; }

 private:
  void Open();
  const EnvSpec shape_;
  const uint32_t per_batch_;
  const uint32_t num_envs_;
  uint32_t next_env_ = 0;  // env of the next transition added
  dds::OwnedBatch open_;
};

}  // namespace flotilla::actor
