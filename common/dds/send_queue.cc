#include "common/dds/send_queue.h"

namespace flotilla::dds {

void SendQueue::Push(std::shared_ptr<const OwnedBatch> batch) {
  counters_.transitions_queued += batch->count;
  counters_.bytes_queued += batch->bytes();
  items_.push_back({kUnnumbered, std::move(batch)});
  // Numbered batches were written once (the learner may hold some of them): only
  // unnumbered ones are dropped, oldest first, and never the one just queued.
  auto it = items_.begin();
  while (counters_.bytes_queued > cap_bytes_ && it != items_.end() - 1) {
    if (it->sequence != kUnnumbered) {
      ++it;
      continue;
    }
    const OwnedBatch& old = *it->batch;
    counters_.transitions_dropped += old.count;
    counters_.transitions_queued -= old.count;
    counters_.bytes_queued -= old.bytes();
    it = items_.erase(it);
  }
}

const SendQueue::Item& SendQueue::Front() {
  Item& f = items_.front();
  if (f.sequence == kUnnumbered) f.sequence = next_sequence_++;
  return f;
}

void SendQueue::PopSent() {
  Item& f = items_.front();
  const OwnedBatch& b = *f.batch;
  ++counters_.batches_sent;
  counters_.transitions_sent += b.count;
  counters_.transitions_queued -= b.count;
  counters_.bytes_queued -= b.bytes();
  if (retain_) {
    counters_.bytes_unacked += b.bytes();
    window_.push_back(std::move(f));
  }
  items_.pop_front();
  while (counters_.bytes_unacked > cap_bytes_ && window_.size() > 1) {
    counters_.transitions_released += window_.front().batch->count;
    PopWindowFront();
  }
}

void SendQueue::PopWindowFront() {
  counters_.bytes_unacked -= window_.front().batch->bytes();
  window_.pop_front();
}

void SendQueue::Acknowledge(uint64_t next_sequence) {
  while (!window_.empty() && window_.front().sequence < next_sequence) {
    counters_.transitions_acked += window_.front().batch->count;
    PopWindowFront();
  }
}

void SendQueue::Rewind(uint64_t from) {
  Acknowledge(from);
  // The whole window goes back to the front, in sequence order, ahead of the waiting ones.
  for (const Item& it : window_) {
    const OwnedBatch& b = *it.batch;
    counters_.transitions_resent += b.count;
    counters_.transitions_sent -= b.count;
    --counters_.batches_sent;
    counters_.transitions_queued += b.count;
    counters_.bytes_queued += b.bytes();
  }
  items_.insert(items_.begin(), window_.begin(), window_.end());
  window_.clear();
  counters_.bytes_unacked = 0;
}

uint64_t SendQueue::unacked_from() const {
  uint64_t lowest = next_sequence_;
  if (!window_.empty()) lowest = window_.front().sequence;
  if (!items_.empty() && items_.front().sequence < lowest) lowest = items_.front().sequence;
  return lowest;
}

}  // namespace flotilla::dds
