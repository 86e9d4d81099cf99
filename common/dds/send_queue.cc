#include "common/dds/send_queue.h"

namespace flotilla::dds {

void SendQueue::Push(std::shared_ptr<const OwnedBatch> batch) {
  counters_.transitions_queued += batch->count;
  counters_.bytes_queued += batch->bytes();
  items_.push_back({next_sequence_++, std::move(batch)});
  while (counters_.bytes_queued > cap_bytes_ && items_.size() > 1) {
    const OwnedBatch& old = *items_.front().batch;
    counters_.transitions_dropped += old.count;
    counters_.transitions_queued -= old.count;
    counters_.bytes_queued -= old.bytes();
    items_.pop_front();
  }
}

void SendQueue::PopSent() {
  const OwnedBatch& b = *items_.front().batch;
  ++counters_.batches_sent;
  counters_.transitions_sent += b.count;
  counters_.transitions_queued -= b.count;
  counters_.bytes_queued -= b.bytes();
  items_.pop_front();
}

}  // namespace flotilla::dds
