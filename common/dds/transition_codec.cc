#include "common/dds/transition_codec.h"

#include "common/checksum.h"
#include "common/dds/sequence.h"

namespace flotilla::dds {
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

size_t TransitionBytes(const EnvSpec& spec) {
  const size_t k = static_cast<size_t>(spec.num_agents);
  return sizeof(float) * k * (2 * spec.obs_dim + spec.action_dim + 1) + 2 * k;
}

uint32_t TransitionsPerBatch(const EnvSpec& spec, uint32_t batch_bytes) {
  const size_t n = batch_bytes / TransitionBytes(spec);
  return n < 1 ? 1u : static_cast<uint32_t>(n);
}

void OwnedBatch::Seal() {
  // Same order as PayloadChecksum, so the ingest recomputes the same value.
  Checksum c;
  bool ignored = true;
  for (const std::vector<float>* v : {&obs, &actions, &rewards, &next_obs}) {
    c.AddFloats(v->data(), v->size(), &ignored);
  }
  c.Add(terminal.data(), terminal.size());
  c.Add(truncated.data(), truncated.size());
  checksum = c.value();
}

void ViewAsSample(const OwnedBatch& b, flotilla_msg_TransitionBatch* m) {
  m->policy_version = b.policy_version;
  m->count = b.count;
  m->num_envs = b.num_envs;
  m->first_env = b.first_env;
  BorrowSequence(b.obs, &m->obs);
  BorrowSequence(b.actions, &m->actions);
  BorrowSequence(b.rewards, &m->rewards);
  BorrowSequence(b.next_obs, &m->next_obs);
  BorrowSequence(b.terminal, &m->terminal);
  BorrowSequence(b.truncated, &m->truncated);
  m->checksum = b.checksum;
}

uint64_t PayloadChecksum(const flotilla_msg_TransitionBatch& b) {
  bool ignored = true;
  return Scan(b, &ignored);
}

std::optional<RejectReason> ValidateBatch(const flotilla_msg_TransitionBatch& b,
                                          const std::string& run, const EnvSpec& spec) {
  if (b.run == nullptr || run != b.run) return RejectReason::kWrongRun;
  if (b.num_agents != static_cast<uint32_t>(spec.num_agents) ||
      b.obs_dim != static_cast<uint32_t>(spec.obs_dim) ||
      b.action_dim != static_cast<uint32_t>(spec.action_dim) || b.count == 0 ||
      (b.num_envs > 0 && b.first_env >= b.num_envs)) {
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

}  // namespace flotilla::dds
