#pragma once

#include <cstdint>
#include <vector>

#include "common/transition_codec.h"
#include "idl/messages.h"

namespace flotilla::actor {

// One batch of transitions in owned, contiguous arrays (the TransitionBatch layout).
struct OwnedBatch {
  uint64_t policy_version = 0;
  uint32_t count = 0;
  std::vector<float> obs, actions, rewards, next_obs;
  std::vector<uint8_t> terminal, truncated;
  uint64_t checksum = 0;  // PayloadChecksum of the arrays, stamped when the batch closes

  // Computes and stores the checksum (call once the arrays are final).
  void Seal();
  size_t bytes() const {
    return sizeof(float) * (obs.size() + actions.size() + rewards.size() + next_obs.size()) +
           terminal.size() + truncated.size();
  }
};

// Points the payload of `m` (count, policy version, the six arrays, checksum) at `b`
// without copying; the caller fills in run, actor, sequence number and shape.
void ViewAsSample(const OwnedBatch& b, flotilla_msg_TransitionBatch* m);

// Collects single transitions (all K agents of one env step) into batches of `per_batch`.
// A batch holds one policy version only: a new version closes the open batch early.
class TransitionBatcher {
 public:
  TransitionBatcher(const TransitionShape& shape, uint32_t per_batch);

  // Rows are K * obs_dim (obs, next_obs), K * action_dim (actions), K (rewards).
  // Returns true when the open batch became full (take it with Take()).
  bool Add(const float* obs, const float* actions, const float* rewards, const float* next_obs,
           bool terminal, bool truncated, uint64_t policy_version);
  bool full() const { return open_.count == per_batch_; }
  bool empty() const { return open_.count == 0; }
  // The open batch (full or partial), leaving a fresh one open.
  OwnedBatch Take();
  // A batch is waiting to close because the version changed (take it before adding).
  bool must_close(uint64_t policy_version) const {
    return open_.count > 0 && open_.policy_version != policy_version;
  }
  uint32_t per_batch() const { return per_batch_; }

 private:
  void Open();
  const TransitionShape shape_;
  const uint32_t per_batch_;
  OwnedBatch open_;
};

}  // namespace flotilla::actor
