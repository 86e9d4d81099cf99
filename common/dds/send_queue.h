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
  uint64_t transitions_dropped = 0;  // oldest data dropped over the memory cap
  uint64_t transitions_queued = 0;   // kept, waiting for a learner
  uint64_t bytes_queued = 0;
};

// The actor's outgoing batches while they wait for a learner: a FIFO that numbers batches
// as they arrive (per actor, from 0, +1 per batch: the learner finds gaps by them) and
// drops the oldest, counted, once the queued bytes exceed the cap. No DDS here: the
// TransitionSender writes the front and pops it once the write succeeded.
class SendQueue {
 public:
  struct Item {
    uint64_t sequence;
    std::shared_ptr<const OwnedBatch> batch;
  };

  explicit SendQueue(size_t cap_bytes) : cap_bytes_(cap_bytes) {}

  // Numbers and queues the batch; beyond the cap the oldest go (never the newest one).
  void Push(std::shared_ptr<const OwnedBatch> batch);
  bool empty() const { return items_.empty(); }
  size_t size() const { return items_.size(); }
  const Item& front() const { return items_.front(); }
  // The front was delivered.
  void PopSent();
  void CountTimeout() { ++counters_.write_timeouts; }
  const SenderCounters& counters() const { return counters_; }

 private:
  const size_t cap_bytes_;
  std::deque<Item> items_;
  uint64_t next_sequence_ = 0;
  SenderCounters counters_;
};

}  // namespace flotilla::dds
