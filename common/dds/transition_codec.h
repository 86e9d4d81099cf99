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

// Bytes one transition of all K agents occupies in a TransitionBatch's payload, with its
// next_obs sent.
size_t TransitionBytes(const EnvSpec& spec);
// How many transitions fill about `batch_bytes` of payload (at least 1). With num_envs > 0
// (envs added in turn), only the last num_envs rows are counted with their next_obs, as
// ElideNextObs leaves them (episode ends add a few more).
uint32_t TransitionsPerBatch(const EnvSpec& spec, uint32_t batch_bytes, uint32_t num_envs = 0);

// One batch of transitions in owned, contiguous arrays (the TransitionBatch layout).
struct OwnedBatch {
  uint64_t policy_version = 0;
  uint32_t count = 0;
  uint32_t num_envs = 0, first_env = 0;  // transition t: env (first_env + t) % num_envs
  std::vector<float> obs, actions, rewards, next_obs;
  std::vector<uint8_t> terminal, truncated;
  std::vector<uint8_t> next_obs_rows;  // as TransitionBatch.next_obs_rows
  uint64_t checksum = 0;               // PayloadChecksum of the arrays, stamped by Seal()

  // Drops every next_obs row that equals, bit for bit, the obs row num_envs later (the same
  // env's next step) and marks the others in next_obs_rows. Needs num_envs > 0 and a full
  // next_obs; call before Seal().
  void ElideNextObs();
  // Computes and stores the checksum (call once the arrays are final).
  void Seal();
  size_t bytes() const {
    return sizeof(float) * (obs.size() + actions.size() + rewards.size() + next_obs.size()) +
           terminal.size() + truncated.size() + next_obs_rows.size();
  }
};

// Payload bytes of a TransitionBatch sample (its seven arrays).
size_t PayloadBytes(const flotilla_msg_TransitionBatch& b);

// The next_obs of every row of a valid batch, [count][K][obs_dim]: the batch's own array
// when nothing was elided, otherwise rebuilt into *scratch.
const float* NextObservations(const flotilla_msg_TransitionBatch& b, std::vector<float>* scratch);

// Points the payload of `m` (count, policy version, env order, the six arrays, checksum) at `b`
// without copying; the caller fills in run, actor, sequence number and shape.
void ViewAsSample(const OwnedBatch& b, flotilla_msg_TransitionBatch* m);

// Why the ingest dropped a batch; every reason has its own counter.
enum class RejectReason { kWrongRun = 0, kWrongShape, kTruncated, kNonFinite, kBadChecksum };
inline constexpr int kNumRejectReasons = 5;
inline constexpr const char* kRejectReasonNames[kNumRejectReasons] = {
    "wrong_run", "wrong_shape", "truncated", "non_finite", "bad_checksum"};

// Checksum of the seven payload arrays, as the actor stamps it.
uint64_t PayloadChecksum(const flotilla_msg_TransitionBatch& b);

// nullopt when the batch belongs to `run`, has `spec`, arrays of `count` transitions (a
// next_obs row left out only where row t + num_envs exists), only finite numbers and the
// right checksum; otherwise the first reason it fails.
std::optional<RejectReason> ValidateBatch(const flotilla_msg_TransitionBatch& b,
                                          const std::string& run, const EnvSpec& spec);

}  // namespace flotilla::dds
