#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

#include "actor/transition_batcher.h"
#include "common/dds_topics.h"

namespace flotilla::actor {

struct SenderCounters {
  uint64_t batches_sent = 0;
  uint64_t transitions_sent = 0;
  uint64_t write_timeouts = 0;       // writes that blocked past write_timeout (back-pressure)
  uint64_t transitions_dropped = 0;  // oldest data dropped over the memory cap
  uint64_t transitions_queued = 0;   // kept, waiting for a learner
  uint64_t bytes_queued = 0;
};

// Streams one actor's batches to the transitions topic (RELIABLE, KEEP_ALL). Batches get
// their sequence numbers when queued, wait in a FIFO while no learner is matched or writes
// time out (retried with exponential back-off), and the oldest are dropped, counted, only
// beyond the memory cap. Data path: Enqueue -> FIFO -> Pump: dds_write (+ flush) -> network.
class TransitionSender {
 public:
  static Result<std::unique_ptr<TransitionSender>> Create(const dds::Domain& domain,
                                                          const std::string& run, uint32_t actor_id,
                                                          const TransitionShape& shape,
                                                          int write_timeout_ms,
                                                          size_t memory_cap_bytes);
  // Takes the batch and queues it (drops the oldest beyond the cap).
  void Enqueue(OwnedBatch batch);
  // Queues a shared, immutable batch (the transport benchmark re-sends one without copying).
  void Enqueue(std::shared_ptr<const OwnedBatch> batch);
  // Writes what it can now: returns when the queue is empty, no learner is matched, or a
  // write timed out (then no write is tried again until the back-off has passed).
  void Pump();
  // Pumps until the queue is empty and the learner acknowledged it all, or the deadline
  // passes; true if everything was delivered.
  bool Drain(std::chrono::steady_clock::time_point deadline);
  bool learner_matched() const;
  const SenderCounters& counters() const { return counters_; }

 private:
  struct Queued {
    uint64_t sequence;
    std::shared_ptr<const OwnedBatch> batch;
  };
  TransitionSender(std::string run, uint32_t actor_id, TransitionShape shape, size_t cap);
  // One write; DDS_RETCODE_OK, DDS_RETCODE_TIMEOUT or another error.
  dds_return_t Write(const Queued& q);

  const std::string run_;
  const uint32_t actor_id_;
  const TransitionShape shape_;
  const size_t cap_bytes_;
  dds::Endpoint writer_;
  std::deque<Queued> queue_;
  uint64_t next_sequence_ = 0;
  std::chrono::milliseconds backoff_{0};
  std::chrono::steady_clock::time_point retry_at_{};
  bool matched_ = false;
  std::chrono::steady_clock::time_point match_checked_at_{};
  SenderCounters counters_;
};

}  // namespace flotilla::actor
