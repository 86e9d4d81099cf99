#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <vector>

namespace flotilla::dds {

// What the ingest has seen of one actor.
struct ActorRecord {
  uint32_t actor_id = 0;
  uint64_t batches = 0;
  uint64_t transitions = 0;
  uint64_t next_sequence = 0;   // the sequence number expected next
  uint64_t gaps = 0;            // batches missing between received ones
  uint64_t policy_version = 0;  // of the newest batch
  std::chrono::steady_clock::time_point last_seen;
  bool alive = false;  // false once DDS liveliness says its writer is gone
};

// Totals over all actors.
struct SequenceCounts {
  uint64_t gaps = 0;          // batches lost (sequence gaps)
  uint64_t out_of_order = 0;  // batches older than one already received
  int actors_alive = 0;
  int actors_gone = 0;
};

// The ingest's per-actor bookkeeping of sequence numbers and presence, without DDS. An
// actor's first batch, or one numbered 0 (the actor restarted), starts its count afresh;
// a jump forward counts the missing batches as gaps; a number below the expected one is
// out of order. Not thread-safe: the ingest holds its lock around every call.
class SequenceTracker {
 public:
  // Records an accepted batch of `count` transitions from `actor_id`.
  void Observe(uint32_t actor_id, uint64_t sequence, uint32_t count, uint64_t policy_version,
               std::chrono::steady_clock::time_point now);
  // The actor's writer is gone (liveliness lost or instance disposed); no-op if unknown.
  void MarkGone(uint32_t actor_id);

  const SequenceCounts& counts() const { return counts_; }
  std::vector<ActorRecord> actors() const;

 private:
  std::map<uint32_t, ActorRecord> actors_;
  SequenceCounts counts_;
};

}  // namespace flotilla::dds
