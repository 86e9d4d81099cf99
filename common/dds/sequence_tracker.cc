#include "common/dds/sequence_tracker.h"

namespace flotilla::dds {

void SequenceTracker::Observe(uint32_t actor_id, uint64_t sequence, uint32_t count,
                              uint64_t policy_version, std::chrono::steady_clock::time_point now) {
  ActorRecord& rec = actors_[actor_id];
  if (!rec.alive) {
    rec.alive = true;
    rec.actor_id = actor_id;
    ++counts_.actors_alive;
    if (rec.batches > 0) --counts_.actors_gone;  // it came back
  }
  if (sequence == 0 || rec.batches == 0) {
    // A (re)started actor, or one that was streaming before this ingest started: nothing
    // before this batch was meant for us.
    rec.next_sequence = sequence;
  } else if (sequence < rec.next_sequence) {
    ++counts_.out_of_order;
  } else if (sequence > rec.next_sequence) {
    const uint64_t missing = sequence - rec.next_sequence;
    rec.gaps += missing;
    counts_.gaps += missing;
  }
  if (sequence >= rec.next_sequence) rec.next_sequence = sequence + 1;
  ++rec.batches;
  rec.transitions += count;
  rec.policy_version = policy_version;
  rec.last_seen = now;
}

void SequenceTracker::MarkGone(uint32_t actor_id) {
  auto rec = actors_.find(actor_id);
  if (rec != actors_.end() && rec->second.alive) {
    rec->second.alive = false;
    --counts_.actors_alive;
    ++counts_.actors_gone;
  }
}

std::vector<ActorRecord> SequenceTracker::actors() const {
  std::vector<ActorRecord> out;
  for (const auto& [id, rec] : actors_) out.push_back(rec);
  return out;
}

}  // namespace flotilla::dds
