#include "common/dds/transition_codec.h"

#include <algorithm>
#include <cstring>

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
  c.Add(b.next_obs_rows._buffer, b.next_obs_rows._length);
  return c.value();
}

bool Sent(const uint8_t* rows, uint32_t t) { return (rows[t / 8] >> (t % 8)) & 1u; }

// Whether next_obs_rows is consistent with count, num_envs and next_obs's length.
bool NextRowsFit(const flotilla_msg_TransitionBatch& b, uint64_t row_floats) {
  const uint32_t n = b.next_obs_rows._length;
  if (n == 0) return b.next_obs._length == uint64_t{b.count} * row_floats;
  if (n != (b.count + 7) / 8 || b.num_envs == 0) return false;
  const uint8_t* rows = b.next_obs_rows._buffer;
  uint64_t sent = 0;
  for (uint32_t t = 0; t < n * 8; ++t) {
    const bool on = Sent(rows, t);
    if (t >= b.count) {
      if (on) return false;  // bits past the last row stay clear
    } else if (on) {
      ++sent;
    } else if (uint64_t{t} + b.num_envs >= b.count) {
      return false;  // left out, but its successor row is not in the batch
    }
  }
  return sent < b.count && b.next_obs._length == sent * row_floats;
}

}  // namespace

size_t TransitionBytes(const EnvSpec& spec) {
  const size_t k = static_cast<size_t>(spec.num_agents);
  return sizeof(float) * k * (2 * spec.obs_dim + spec.action_dim + 1) + 2 * k;
}

uint32_t TransitionsPerBatch(const EnvSpec& spec, uint32_t batch_bytes, uint32_t num_envs) {
  const size_t full = TransitionBytes(spec);
  const size_t next = sizeof(float) * spec.num_agents * spec.obs_dim;
  size_t n = batch_bytes / full;
  // With n > num_envs rows, only num_envs carry their next_obs (plus one bit each).
  if (num_envs > 0 && n > num_envs) {
    const size_t fixed = num_envs * next;
    if (batch_bytes > fixed) n = std::max(n, (batch_bytes - fixed) * 8 / ((full - next) * 8 + 1));
  }
  return n < 1 ? 1u : static_cast<uint32_t>(n);
}

void OwnedBatch::ElideNextObs() {
  const size_t row = count > 0 ? next_obs.size() / count : 0;
  if (num_envs == 0 || count <= num_envs || row == 0) return;
  std::vector<uint8_t> rows((count + 7) / 8, 0);
  size_t kept = 0;
  for (uint32_t t = 0; t < count; ++t) {
    const float* next = next_obs.data() + t * row;
    const bool same = t + num_envs < count && std::memcmp(next, obs.data() + (t + num_envs) * row,
                                                          row * sizeof(float)) == 0;
    if (same) continue;
    rows[t / 8] |= static_cast<uint8_t>(1u << (t % 8));
    std::memmove(next_obs.data() + kept * row, next, row * sizeof(float));
    ++kept;
  }
  if (kept == count) return;
  next_obs.resize(kept * row);
  next_obs_rows = std::move(rows);
}

size_t PayloadBytes(const flotilla_msg_TransitionBatch& b) {
  return sizeof(float) *
             (size_t{b.obs._length} + b.actions._length + b.rewards._length + b.next_obs._length) +
         b.terminal._length + b.truncated._length + b.next_obs_rows._length;
}

const float* NextObservations(const flotilla_msg_TransitionBatch& b, std::vector<float>* scratch) {
  if (b.next_obs_rows._length == 0) return b.next_obs._buffer;
  const size_t row = size_t{b.num_agents} * b.obs_dim;
  scratch->resize(size_t{b.count} * row);
  const float* sent = b.next_obs._buffer;
  for (uint32_t t = 0; t < b.count; ++t) {
    const float* from = b.obs._buffer + (t + b.num_envs) * row;
    if (Sent(b.next_obs_rows._buffer, t)) {
      from = sent;
      sent += row;
    }
    std::copy_n(from, row, scratch->data() + t * row);
  }
  return scratch->data();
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
  c.Add(next_obs_rows.data(), next_obs_rows.size());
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
  BorrowSequence(b.next_obs_rows, &m->next_obs_rows);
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
  if (b.obs._length != per_agent * b.obs_dim || b.actions._length != per_agent * b.action_dim ||
      b.rewards._length != per_agent || b.terminal._length != per_agent ||
      b.truncated._length != per_agent || !NextRowsFit(b, uint64_t{b.num_agents} * b.obs_dim)) {
    return RejectReason::kTruncated;
  }
  bool all_finite = true;
  const uint64_t checksum = Scan(b, &all_finite);
  if (!all_finite) return RejectReason::kNonFinite;
  if (checksum != b.checksum) return RejectReason::kBadChecksum;
  return std::nullopt;
}

}  // namespace flotilla::dds
