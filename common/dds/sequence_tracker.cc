#include "common/dds/sequence_tracker.h"

namespace flotilla::dds {
namespace {

// More skipped numbers than this in one jump are counted, not remembered one by one: no
// actor keeps that many batches for a resend.
constexpr uint64_t kMaxRemembered = 1 << 16;

}  // namespace

SequenceTracker::SequenceTracker(const std::vector<ActorRecord>& ledger) {
  for (ActorRecord rec : ledger) {
    rec.alive = false;
    rec.gone = false;
    counts_.gaps += rec.gaps;
    lives_[{rec.actor_id, rec.incarnation}] = std::move(rec);
  }
}

bool SequenceTracker::Wanted(uint32_t actor_id, uint64_t incarnation, uint64_t sequence) const {
  auto cur = current_.find(actor_id);
  if (incarnation == 0) {
    // A sender without incarnations restarts at 0; otherwise its current life applies.
    if (cur == current_.end() || sequence == 0 || cur->second.second != 0) return true;
  }
  auto life = lives_.find({actor_id, incarnation});
  if (life == lives_.end() || life->second.batches == 0) return true;
  const ActorRecord& rec = life->second;
  return sequence >= rec.next_sequence || rec.missing.count(sequence) > 0;
}

ActorRecord& SequenceTracker::LifeOf(uint32_t actor_id, uint64_t incarnation, uint64_t sequence) {
  const Key key{actor_id, incarnation};
  auto cur = current_.find(actor_id);
  const bool legacy_restart = incarnation == 0 && sequence == 0;
  if (cur != current_.end() && cur->second == key && !legacy_restart) {
    return lives_[key];
  }
  // Another life of this actor id: the old one ends here.
  bool was_alive = false;
  if (cur != current_.end()) {
    ActorRecord& old = lives_[cur->second];
    was_alive = old.alive;
    old.alive = false;
    if (old.gone) {  // the actor id is back, in its new life
      old.gone = false;
      --counts_.actors_gone;
    }
  }
  ActorRecord& rec = lives_[key];
  if (legacy_restart) {
    counts_.gaps -= rec.gaps;
    rec = ActorRecord{};
  }
  rec.actor_id = actor_id;
  rec.incarnation = incarnation;
  current_[actor_id] = key;
  if (was_alive) rec.alive = true;  // one actor, still alive, in its new life
  return rec;
}

void SequenceTracker::Skip(ActorRecord* rec, uint64_t from, uint64_t to) {
  if (to <= from) return;
  const uint64_t n = to - from;
  rec->gaps += n;
  counts_.gaps += n;
  if (n > kMaxRemembered) return;
  for (uint64_t s = from; s < to; ++s) rec->missing.insert(s);
}

void SequenceTracker::Observe(uint32_t actor_id, uint64_t incarnation, uint64_t sequence,
                              uint64_t unacked_from, uint32_t count, uint64_t policy_version,
                              std::chrono::steady_clock::time_point now) {
  ActorRecord& rec = LifeOf(actor_id, incarnation, sequence);
  if (!rec.alive) {
    rec.alive = true;
    ++counts_.actors_alive;
    if (rec.gone) {  // it came back
      rec.gone = false;
      --counts_.actors_gone;
    }
  }
  if (rec.batches == 0) {
    // A life's first batch. Before it, only what its actor still holds can come (written
    // again to this learner after a restart); a sender without incarnations says nothing.
    rec.next_sequence = sequence;
    if (incarnation != 0 && unacked_from < sequence) Skip(&rec, unacked_from, sequence);
  } else if (sequence < rec.next_sequence) {
    if (rec.missing.erase(sequence) == 0) {
      ++counts_.out_of_order;
      return;
    }
    --rec.gaps;
    --counts_.gaps;
    ++counts_.refilled;
  } else {
    Skip(&rec, rec.next_sequence, sequence);
  }
  if (incarnation != 0) {
    // The actor gave these up: they will not come, and stay counted as gaps.
    while (!rec.missing.empty() && *rec.missing.begin() < unacked_from) {
      rec.missing.erase(rec.missing.begin());
    }
  }
  if (sequence >= rec.next_sequence) rec.next_sequence = sequence + 1;
  ++rec.batches;
  rec.transitions += count;
  rec.policy_version = policy_version;
  rec.last_seen = now;
}

void SequenceTracker::MarkGone(uint32_t actor_id) {
  auto cur = current_.find(actor_id);
  if (cur == current_.end()) return;
  ActorRecord& rec = lives_[cur->second];
  if (rec.alive) {
    rec.alive = false;
    rec.gone = true;
    --counts_.actors_alive;
    ++counts_.actors_gone;
  }
}

std::vector<ActorRecord> SequenceTracker::actors() const {
  std::vector<ActorRecord> out;
  for (const auto& [id, key] : current_) out.push_back(lives_.at(key));
  return out;
}

std::vector<ActorRecord> SequenceTracker::ledger() const {
  std::vector<ActorRecord> out;
  for (const auto& [key, rec] : lives_) out.push_back(rec);
  return out;
}

}  // namespace flotilla::dds
