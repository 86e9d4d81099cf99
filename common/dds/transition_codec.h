#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/env_spec.h"
#include "idl/messages.h"

namespace flotilla::dds {

// The TransitionBatch topic's codec: what the actor's sender stamps and the learner's
// ingest checks, side by side.

// Bytes one transition of all K agents occupies in a TransitionBatch's payload.
size_t TransitionBytes(const EnvSpec& spec);
// How many transitions fill about `batch_bytes` of payload (at least 1).
uint32_t TransitionsPerBatch(const EnvSpec& spec, uint32_t batch_bytes);

// One batch of transitions in owned, contiguous arrays (the TransitionBatch layout).
struct OwnedBatch {
  uint64_t policy_version = 0;
  uint32_t count = 0;
  uint32_t num_envs = 0, first_env = 0;  // transition t: env (first_env + t) % num_envs
  std::vector<float> obs, actions, rewards, next_obs;
  std::vector<uint8_t> terminal, truncated;
  uint64_t checksum = 0;  // PayloadChecksum of the arrays, stamped by Seal()

  // Computes and stores the checksum (call once the arrays are final).
  void Seal();
  size_t bytes() const {
    return sizeof(float) * (obs.size() + actions.size() + rewards.size() + next_obs.size()) +
           terminal.size() + truncated.size();
  }
};

// Points the payload of `m` (count, policy version, env order, the six arrays, checksum) at `b`
// without copying; the caller fills in run, actor, sequence number and shape.
void ViewAsSample(const OwnedBatch& b, flotilla_msg_TransitionBatch* m);

// Why the ingest dropped a batch; every reason has its own counter.
enum class RejectReason { kWrongRun = 0, kWrongShape, kTruncated, kNonFinite, kBadChecksum };
inline constexpr int kNumRejectReasons = 5;
inline constexpr const char* kRejectReasonNames[kNumRejectReasons] = {
    "wrong_run", "wrong_shape", "truncated", "non_finite", "bad_checksum"};

// Checksum of the six payload arrays, as the actor stamps it.
uint64_t PayloadChecksum(const flotilla_msg_TransitionBatch& b);

// nullopt when the batch belongs to `run`, has `spec`, arrays of `count` transitions,
// only finite numbers and the right checksum; otherwise the first reason it fails.
std::optional<RejectReason> ValidateBatch(const flotilla_msg_TransitionBatch& b,
                                          const std::string& run, const EnvSpec& spec);

}  // namespace flotilla::dds
