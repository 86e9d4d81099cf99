#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>

#include "common/dds/transition_codec.h"

namespace flotilla::dds {

struct SenderCounters {
  uint64_t batches_sent = 0;
  uint64_t transitions_sent = 0;
  uint64_t write_timeouts = 0;       // writes that blocked past write_timeout (back-pressure)
  uint64_t transitions_dropped = 0;  // oldest unsent data dropped over the memory cap
  uint64_t transitions_queued = 0;   // kept, waiting for a learner
  uint64_t bytes_queued = 0;
  uint64_t transitions_acked = 0;   // the learner acknowledged them (LearnerStatus.acks)
  uint64_t transitions_resent = 0;  // written again to a restarted learner
  // Written, unacknowledged, and let go because the window of kept batches was full: a
  // learner that restarts now may miss them (it counts them as gaps).
  uint64_t transitions_released = 0;
  uint64_t bytes_unacked = 0;
};

// The actor's outgoing batches, from production until the learner acknowledges them. A
// FIFO of batches waiting to be written, whose front gets the next sequence number when it
// is first written (per actor life, from 0, +1 per batch: the learner finds gaps by them,
// and a batch dropped unwritten leaves none); over the cap the oldest unnumbered batches
// are dropped, counted. Written batches move to a window of unacknowledged ones until the
// learner acknowledges them (Acknowledge) or, when a new learner incarnation holds fewer,
// go back to the front to be written again (Rewind). No DDS here: the TransitionSender
// writes the front and pops it once the write succeeded.
class SendQueue {
 public:
  struct Item {
    uint64_t sequence = kUnnumbered;
    std::shared_ptr<const OwnedBatch> batch;
  };
  static constexpr uint64_t kUnnumbered = ~uint64_t{0};

  // cap_bytes bounds the waiting batches and, separately, the unacknowledged window;
  // retain = false keeps no window (nothing is ever written again).
  explicit SendQueue(size_t cap_bytes, bool retain = false)
      : cap_bytes_(cap_bytes), retain_(retain) {}

  // Queues the batch; beyond the cap the oldest unnumbered ones go (never the newest one).
  void Push(std::shared_ptr<const OwnedBatch> batch);
  bool empty() const { return items_.empty(); }
  size_t size() const { return items_.size(); }
  // The next batch to write, numbered on first use.
  const Item& Front();
  // The front was delivered: it waits in the window for the learner's acknowledgement.
  void PopSent();
  void CountTimeout() { ++counters_.write_timeouts; }
  // The learner holds every batch numbered below next_sequence.
  void Acknowledge(uint64_t next_sequence);
  // A learner of another incarnation holds those below `from`: the window's batches from
  // there on go back to the front, in order, with their numbers.
  void Rewind(uint64_t from);
  // The lowest sequence number still held for a resend (the next to be numbered if none).
  uint64_t unacked_from() const;
  size_t unacked() const { return window_.size(); }
  const SenderCounters& counters() const { return counters_; }

 private:
  void PopWindowFront();

  const size_t cap_bytes_;
  const bool retain_;
  std::deque<Item> items_;   // to write: numbered ones (rewound, or a timed-out front) first
  std::deque<Item> window_;  // written, not yet acknowledged, in sequence order
  uint64_t next_sequence_ = 0;
  SenderCounters counters_;
};

}  // namespace flotilla::dds
