#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <set>
#include <utility>
#include <vector>

namespace flotilla::dds {

// What the ingest has seen of one actor life (an actor id and the incarnation it drew at
// start; incarnation 0: a sender that does not say, whose restart shows as sequence 0).
struct ActorRecord {
  uint32_t actor_id = 0;
  uint64_t incarnation = 0;
  uint64_t batches = 0;
  uint64_t transitions = 0;
  uint64_t next_sequence = 0;  // one past the highest sequence number received
  // Sequence numbers skipped and not received since, that the actor may still send (it
  // holds everything from its unacked_from on).
  std::set<uint64_t> missing;
  uint64_t gaps = 0;            // batches missing: those in `missing` and those given up
  uint64_t policy_version = 0;  // of the newest batch
  std::chrono::steady_clock::time_point last_seen;
  bool alive = false;  // false once DDS liveliness says its writer is gone
  bool gone = false;   // counted in actors_gone

  // Every batch numbered below this was received: what the learner acknowledges.
  uint64_t contiguous() const { return missing.empty() ? next_sequence : *missing.begin(); }
};

// Totals over all actors.
struct SequenceCounts {
  uint64_t gaps = 0;          // batches missing (sequence gaps)
  uint64_t out_of_order = 0;  // duplicates: batches received before (dropped)
  uint64_t refilled = 0;      // gaps filled later (a batch written again after a restart)
  int actors_alive = 0;
  int actors_gone = 0;
};

// The ingest's per-actor-life bookkeeping of sequence numbers and presence, without DDS: its
// ledger, which the learner checkpoints with the replay table. A life's first batch starts its
// count; a jump forward records the skipped numbers as missing (gaps) until they arrive or the
// actor says it no longer holds them; a number received before is a duplicate. Not
// thread-safe: the ingest holds its lock around every call.
class SequenceTracker {
 public:
  SequenceTracker() = default;
  // Continues from a checkpointed ledger (every life not alive until it sends again).
  explicit SequenceTracker(const std::vector<ActorRecord>& ledger);

  // False for a batch received before (drop it).
  bool Wanted(uint32_t actor_id, uint64_t incarnation, uint64_t sequence) const;
  // Records an accepted batch of `count` transitions; `unacked_from` is the lowest sequence
  // number its actor still holds.
  void Observe(uint32_t actor_id, uint64_t incarnation, uint64_t sequence, uint64_t unacked_from,
               uint32_t count, uint64_t policy_version, std::chrono::steady_clock::time_point now);
  // The actor's writer is gone (liveliness lost or instance disposed); no-op if unknown.
  void MarkGone(uint32_t actor_id);

  const SequenceCounts& counts() const { return counts_; }
  // The current life of each actor id heard from by this process.
  std::vector<ActorRecord> actors() const;
  // Every life, for the checkpoint.
  std::vector<ActorRecord> ledger() const;

 private:
  using Key = std::pair<uint32_t, uint64_t>;  // actor id, incarnation
  ActorRecord& LifeOf(uint32_t actor_id, uint64_t incarnation, uint64_t sequence);
  void Skip(ActorRecord* rec, uint64_t from, uint64_t to);

  std::map<Key, ActorRecord> lives_;
  std::map<uint32_t, Key> current_;  // actor id -> its newest life
  SequenceCounts counts_;
};

}  // namespace flotilla::dds
