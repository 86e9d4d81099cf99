#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "idl/messages.h"

namespace flotilla {

// The fixed shape every transition of a run has (from the scenario).
struct TransitionShape {
  uint32_t num_agents = 0;
  uint32_t obs_dim = 0;
  uint32_t action_dim = 0;

  // Bytes one transition of all K agents occupies in a TransitionBatch.
  size_t bytes() const {
    return sizeof(float) * num_agents * (2 * obs_dim + action_dim + 1) + 2 * num_agents;
  }
  // How many transitions fill about `batch_bytes` of payload (at least 1).
  uint32_t PerBatch(uint32_t batch_bytes) const {
    const size_t n = batch_bytes / bytes();
    return n < 1 ? 1u : static_cast<uint32_t>(n);
  }
};

// Why the ingest dropped a batch; every reason has its own counter.
enum class RejectReason { kWrongRun = 0, kWrongShape, kTruncated, kNonFinite, kBadChecksum };
inline constexpr int kNumRejectReasons = 5;
inline constexpr const char* kRejectReasonNames[kNumRejectReasons] = {
    "wrong_run", "wrong_shape", "truncated", "non_finite", "bad_checksum"};

// Checksum of the six payload arrays, as the actor stamps it.
uint64_t PayloadChecksum(const flotilla_msg_TransitionBatch& b);

// nullopt when the batch belongs to `run`, has `shape`, arrays of `count` transitions,
// only finite numbers and the right checksum; otherwise the first reason it fails.
std::optional<RejectReason> ValidateBatch(const flotilla_msg_TransitionBatch& b,
                                          const std::string& run, const TransitionShape& shape);

}  // namespace flotilla
