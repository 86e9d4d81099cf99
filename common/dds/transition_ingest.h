#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/latency_histogram.h"
#include "common/dds/sequence_tracker.h"
#include "common/dds/topics.h"
#include "common/dds/transition_codec.h"
#include "common/env_spec.h"

namespace flotilla::dds {

// The SequenceTracker's totals (gaps, out of order, actors alive and gone) and the ingest's own.
struct IngestCounters : SequenceCounts {
  uint64_t batches = 0;
  uint64_t transitions = 0;
  uint64_t bytes = 0;        // payload bytes of accepted batches
  uint64_t duplicates = 0;   // batches held already (written again after a restart), dropped
  LatencyHistogram latency;  // write -> accept, per accepted batch
  std::array<uint64_t, kNumRejectReasons> rejected{};

  uint64_t total_rejected() const {
    uint64_t n = 0;
    for (uint64_t r : rejected) n += r;
    return n;
  }
};

// The learner's side of the transitions topic. Data path: DDS reader (RELIABLE, KEEP_ALL)
// -> data-available listener takes into a ring of reused samples (on Cyclone's receive
// thread: a take and nothing else) -> ingest thread: ValidateBatch -> duplicate check ->
// sink -> ledger (SequenceTracker, whose contiguous numbers the learner acknowledges), with
// counters and liveliness. The ring, not a waitset
// wake-up per sample, keeps Cyclone's receive thread from waiting on the ingest, and the
// ingest thread is woken once per kWakeBatches while data streams (README, "Measured"). A bad batch
// is counted by reason and dropped; nothing stops the thread but destruction.
class TransitionIngest {
 public:
  // Called on the ingest thread for every accepted batch; must not keep the reference.
  using Sink = std::function<void(const flotilla_msg_TransitionBatch&)>;

  // Starts receiving run `run`'s transitions of shape `shape` on `domain`, its ledger
  // continuing `ledger` (a resumed learner's).
  static Result<std::unique_ptr<TransitionIngest>> Start(const Domain& domain,
                                                         const std::string& run,
                                                         const EnvSpec& spec, Sink sink,
                                                         SequenceTracker ledger = {});
  ~TransitionIngest();
  TransitionIngest(const TransitionIngest&) = delete;
  TransitionIngest& operator=(const TransitionIngest&) = delete;

  IngestCounters counters() const;
  std::vector<ActorRecord> actors() const;
  // Every actor life's record, for the checkpoint (SequenceTracker::ledger()).
  std::vector<ActorRecord> ledger() const;
  // Runs fn while no batch is between its duplicate check and its ledger entry (the sink
  // included), so fn sees the sink's state and the ledger agree: a checkpoint.
  template <typename Fn>
  auto WhilePaused(Fn fn) {
    std::lock_guard<std::mutex> lock(accept_mu_);
    return fn();
  }
  // Waits until pred(counters) holds or the timeout passes; returns whether it held.
  bool WaitUntil(const std::function<bool(const IngestCounters&)>& pred,
                 std::chrono::milliseconds timeout) const;

 private:
  TransitionIngest(std::string run, EnvSpec spec, Sink sink, SequenceTracker ledger);
  void Loop();
  // Takes from `reader` into free ring slots, in arrival order (the listener and the ingest
  // thread both call it; take_mu_ keeps their takes in order).
  void Fill(dds_entity_t reader);
  static void OnDataAvailable(dds_entity_t reader, void* arg);
  void Handle(const flotilla_msg_TransitionBatch& b, const dds_sample_info_t& info);
  void CheckLiveliness();
  // What the ingest thread does when the ring runs empty (see the .cc).
  void AfterDrain();
  std::chrono::steady_clock::time_point liveliness_checked_at_{};  // ingest thread only
  static constexpr std::chrono::milliseconds kLivelinessEvery{10};
  void Accept(const flotilla_msg_TransitionBatch& b, dds_instance_handle_t publication,
              double latency_s);

  const std::string run_;
  const EnvSpec spec_;
  Sink sink_;
  Endpoint reader_;
  std::thread thread_;
  std::atomic<bool> stop_{false};

  static constexpr size_t kRing = 64;
  std::array<flotilla_msg_TransitionBatch, kRing> ring_{};
  std::array<dds_sample_info_t, kRing> ring_info_{};
  std::mutex take_mu_;
  std::mutex ring_mu_;
  std::condition_variable ring_cv_;
  size_t ring_head_ = 0;   // guarded by ring_mu_: oldest filled slot
  size_t ring_count_ = 0;  // guarded by ring_mu_: filled slots
  // Guarded by ring_mu_: the ring count that wakes the waiting ingest thread (0: not waiting).
  size_t wake_at_ = 0;
  bool left_behind_ = false;  // guarded by ring_mu_: the listener found the ring full
  static constexpr size_t kWakeBatches = 16;
  static constexpr std::chrono::microseconds kStreamingWait{1000};
  static constexpr std::chrono::milliseconds kIdleWait{50};

  std::mutex accept_mu_;  // held from the duplicate check to the ledger entry
  mutable std::mutex mu_;
  mutable std::condition_variable changed_;
  IngestCounters counters_;    // guarded by mu_; counters() fills its SequenceCounts part
  SequenceTracker sequences_;  // guarded by mu_
  std::map<dds_instance_handle_t, uint32_t> publication_actor_;  // guarded by mu_
};

}  // namespace flotilla::dds
