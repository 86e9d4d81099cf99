#include "common/dds/send_queue.h"

#include <gtest/gtest.h>

namespace flotilla::dds {
namespace {

std::shared_ptr<const OwnedBatch> Batch(uint32_t count) {
  auto b = std::make_shared<OwnedBatch>();
  b->count = count;
  b->obs.assign(count * 10, 0.0f);  // 40 bytes per transition
  return b;
}

TEST(SendQueueTest, NumbersBatchesInArrivalOrderAndCountsWhatWasSent) {
  SendQueue q(/*cap_bytes=*/1 << 20);
  for (int i = 0; i < 3; ++i) q.Push(Batch(5));
  EXPECT_EQ(q.counters().transitions_queued, 15u);
  for (uint64_t want = 0; want < 3; ++want) {
    ASSERT_FALSE(q.empty());
    EXPECT_EQ(q.front().sequence, want);
    q.PopSent();
  }
  EXPECT_TRUE(q.empty());
  EXPECT_EQ(q.counters().batches_sent, 3u);
  EXPECT_EQ(q.counters().transitions_sent, 15u);
  EXPECT_EQ(q.counters().transitions_queued, 0u);
  EXPECT_EQ(q.counters().bytes_queued, 0u);
}

TEST(SendQueueTest, DropsTheOldestBeyondTheCapAndKeepsTheNewest) {
  // Each batch is 10 transitions * 40 bytes = 400 bytes; the cap holds two of them.
  SendQueue q(/*cap_bytes=*/800);
  for (int i = 0; i < 5; ++i) q.Push(Batch(10));
  EXPECT_EQ(q.size(), 2u);
  EXPECT_EQ(q.front().sequence, 3u);  // 0, 1 and 2 were dropped, in that order
  EXPECT_EQ(q.counters().transitions_dropped, 30u);
  EXPECT_EQ(q.counters().transitions_queued, 20u);
  EXPECT_EQ(q.counters().bytes_queued, 800u);
}

TEST(SendQueueTest, KeepsOneBatchLargerThanTheCap) {
  SendQueue q(/*cap_bytes=*/100);
  q.Push(Batch(10));
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.counters().transitions_dropped, 0u);
  q.Push(Batch(10));
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.front().sequence, 1u);
  EXPECT_EQ(q.counters().transitions_dropped, 10u);
}

}  // namespace
}  // namespace flotilla::dds
