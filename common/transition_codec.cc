#include "common/transition_codec.h"

#include <cstring>

#include "common/checksum.h"

namespace flotilla {
namespace {

// Non-finite floats have all exponent bits set; testing bits keeps the loop vectorisable.
bool AllFinite(const dds_sequence_float& s) {
  uint32_t bad = 0;
  for (uint32_t i = 0; i < s._length; ++i) {
    uint32_t bits;
    std::memcpy(&bits, &s._buffer[i], 4);
    bad |= static_cast<uint32_t>((bits & 0x7F800000u) == 0x7F800000u);
  }
  return bad == 0;
}

}  // namespace

uint64_t PayloadChecksum(const flotilla_msg_TransitionBatch& b) {
  Checksum c;
  for (const dds_sequence_float* s : {&b.obs, &b.actions, &b.rewards, &b.next_obs}) {
    c.Add(s->_buffer, sizeof(float) * s->_length);
  }
  c.Add(b.terminal._buffer, b.terminal._length);
  c.Add(b.truncated._buffer, b.truncated._length);
  return c.value();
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
  for (const dds_sequence_float* s : {&b.obs, &b.actions, &b.rewards, &b.next_obs}) {
    if (!AllFinite(*s)) return RejectReason::kNonFinite;
  }
  if (PayloadChecksum(b) != b.checksum) return RejectReason::kBadChecksum;
  return std::nullopt;
}

}  // namespace flotilla
