#include "common/transition_codec.h"

#include "common/checksum.h"

namespace flotilla {
namespace {

// One pass over the payload: the checksum, and whether every float is finite.
uint64_t Scan(const flotilla_msg_TransitionBatch& b, bool* all_finite) {
  Checksum c;
  for (const dds_sequence_float* s : {&b.obs, &b.actions, &b.rewards, &b.next_obs}) {
    c.AddFloats(s->_buffer, s->_length, all_finite);
  }
  c.Add(b.terminal._buffer, b.terminal._length);
  c.Add(b.truncated._buffer, b.truncated._length);
  return c.value();
}

}  // namespace

uint64_t PayloadChecksum(const flotilla_msg_TransitionBatch& b) {
  bool ignored = true;
  return Scan(b, &ignored);
}

std::optional<RejectReason> ValidateBatch(const flotilla_msg_TransitionBatch& b,
                                          const std::string& run, const TransitionShape& shape) {
  if (b.run == nullptr || run != b.run) return RejectReason::kWrongRun;
  if (b.num_agents != shape.num_agents || b.obs_dim != shape.obs_dim ||
      b.action_dim != shape.action_dim || b.count == 0) {
    return RejectReason::kWrongShape;
  }
  const uint64_t per_agent = static_cast<uint64_t>(b.count) * b.num_agents;
  if (b.obs._length != per_agent * b.obs_dim || b.next_obs._length != per_agent * b.obs_dim ||
      b.actions._length != per_agent * b.action_dim || b.rewards._length != per_agent ||
      b.terminal._length != per_agent || b.truncated._length != per_agent) {
    return RejectReason::kTruncated;
  }
  bool all_finite = true;
  const uint64_t checksum = Scan(b, &all_finite);
  if (!all_finite) return RejectReason::kNonFinite;
  if (checksum != b.checksum) return RejectReason::kBadChecksum;
  return std::nullopt;
}

}  // namespace flotilla
