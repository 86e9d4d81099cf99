#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "common/dds/send_queue.h"
#include "common/dds/topics.h"
#include "common/dds/transition_codec.h"
#include "common/env_spec.h"

namespace flotilla::dds {

// Streams one actor's batches to the transitions topic (RELIABLE, KEEP_ALL). Batches wait in
// a FIFO while no learner is matched, while the owner holds them (the learner went silent)
// or writes time out (retried with exponential back-off), get their sequence numbers when
// first written, and the oldest unwritten are dropped, counted, only beyond the memory cap.
// With `retain`, written batches stay in a window until the learner acknowledges them, and
// go out again when a restarted learner holds fewer (SendQueue).
// Data path: Enqueue -> FIFO -> Pump: dds_write (+ flush) -> network -> window.
// Threads: Enqueue, Hold, Acknowledge and counters may come from any thread; Pump, Rewind and
// Drain from one. Writes are made without the lock, so a producer never waits on a write that
// blocks in the kernel (a cut-off peer can hold a send for seconds).
class TransitionSender {
 public:
  static Result<std::unique_ptr<TransitionSender>> Create(
      const Domain& domain, const std::string& run, uint32_t actor_id, const EnvSpec& spec,
      int write_timeout_ms, size_t memory_cap_bytes, uint64_t incarnation = 0, bool retain = false);
  // Takes the batch and queues it (drops the oldest beyond the cap).
  void Enqueue(OwnedBatch batch);
  // Queues a shared, immutable batch (the transport benchmark re-sends one without copying).
  void Enqueue(std::shared_ptr<const OwnedBatch> batch);
  // Writes what it can now: returns when the queue is empty, no learner is matched, the
  // batches are held, or a write timed out (then no write is tried again until the back-off
  // has passed).
  void Pump();
  // While held, Pump writes nothing: a learner that is cut off stays matched until its lease
  // ends, and writes to it would fill the writer's cache and then block the writing thread
  // on every batch. Held batches wait in the FIFO, within the memory cap.
  void Hold(bool hold) { held_ = hold; }
  // The learner (LearnerStatus.acks) holds every batch numbered below next_sequence.
  void Acknowledge(uint64_t next_sequence);
  // A learner of a new incarnation holds those below `from`: the rest is written again.
  void Rewind(uint64_t from);
  // Pumps until the queue is empty and the learner acknowledged it all, or the deadline
  // passes; true if everything was delivered.
  bool Drain(std::chrono::steady_clock::time_point deadline);
  bool learner_matched() const;
  SenderCounters counters() const;

 private:
  TransitionSender(std::string run, uint32_t actor_id, uint64_t incarnation, EnvSpec spec,
                   size_t cap, bool retain);
  // Nothing to write now: the queue is empty or held.
  bool Idle() const;
  // One write; DDS_RETCODE_OK, DDS_RETCODE_TIMEOUT or another error.
  dds_return_t Write(const SendQueue::Item& q, uint64_t unacked_from);

  const std::string run_;
  const uint32_t actor_id_;
  const uint64_t incarnation_;
  const EnvSpec spec_;
  Endpoint writer_;
  mutable std::mutex mu_;
  SendQueue queue_;  // guarded by mu_
  std::atomic<bool> held_{false};
  std::chrono::milliseconds backoff_{0};
  std::chrono::steady_clock::time_point retry_at_{};
  bool matched_ = false;
  std::chrono::steady_clock::time_point match_checked_at_{};
};

}  // namespace flotilla::dds
