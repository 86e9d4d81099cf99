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

TEST(SendQueueTest, NumbersBatchesWhenFirstWrittenAndCountsWhatWasSent) {
  SendQueue q(/*cap_bytes=*/1 << 20);
  for (int i = 0; i < 3; ++i) q.Push(Batch(5));
  EXPECT_EQ(q.counters().transitions_queued, 15u);
  for (uint64_t want = 0; want < 3; ++want) {
    ASSERT_FALSE(q.empty());
    EXPECT_EQ(q.Front().sequence, want);
    EXPECT_EQ(q.Front().sequence, want);  // a retried write keeps its number
    q.PopSent();
  }
  EXPECT_TRUE(q.empty());
  EXPECT_EQ(q.counters().batches_sent, 3u);
  EXPECT_EQ(q.counters().transitions_sent, 15u);
  EXPECT_EQ(q.counters().transitions_queued, 0u);
  EXPECT_EQ(q.counters().bytes_queued, 0u);
  EXPECT_EQ(q.unacked(), 0u);  // without retain nothing is kept
}

TEST(SendQueueTest, DropsTheOldestBeyondTheCapWithoutLeavingAGapInTheNumbers) {
  // Each batch is 10 transitions * 40 bytes = 400 bytes; the cap holds two of them.
  SendQueue q(/*cap_bytes=*/800);
  for (int i = 0; i < 5; ++i) q.Push(Batch(10));
  EXPECT_EQ(q.size(), 2u);
  EXPECT_EQ(q.Front().sequence, 0u);  // the dropped ones were never numbered
  EXPECT_EQ(q.counters().transitions_dropped, 30u);
  EXPECT_EQ(q.counters().transitions_queued, 20u);
  EXPECT_EQ(q.counters().bytes_queued, 800u);
}

TEST(SendQueueTest, NeverDropsABatchThatWasNumbered) {
  SendQueue q(/*cap_bytes=*/800);
  q.Push(Batch(10));
  EXPECT_EQ(q.Front().sequence, 0u);  // a write was tried (and timed out)
  for (int i = 0; i < 3; ++i) q.Push(Batch(10));
  EXPECT_EQ(q.size(), 2u);
  EXPECT_EQ(q.Front().sequence, 0u);  // kept; the unnumbered ones went instead
  EXPECT_EQ(q.counters().transitions_dropped, 20u);
}

TEST(SendQueueTest, KeepsOneBatchLargerThanTheCap) {
  SendQueue q(/*cap_bytes=*/100);
  q.Push(Batch(10));
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.counters().transitions_dropped, 0u);
  q.Push(Batch(10));
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.counters().transitions_dropped, 10u);
}

TEST(SendQueueTest, KeepsWrittenBatchesUntilAcknowledged) {
  SendQueue q(/*cap_bytes=*/1 << 20, /*retain=*/true);
  for (int i = 0; i < 4; ++i) q.Push(Batch(5));
  for (int i = 0; i < 4; ++i) {
    q.Front();
    q.PopSent();
  }
  EXPECT_EQ(q.unacked(), 4u);
  EXPECT_EQ(q.unacked_from(), 0u);
  q.Acknowledge(3);  // the learner holds 0, 1 and 2
  EXPECT_EQ(q.unacked(), 1u);
  EXPECT_EQ(q.unacked_from(), 3u);
  EXPECT_EQ(q.counters().transitions_acked, 15u);
  q.Acknowledge(4);
  EXPECT_EQ(q.unacked(), 0u);
  EXPECT_EQ(q.unacked_from(), 4u);  // the next number to be given
  EXPECT_EQ(q.counters().bytes_unacked, 0u);
}

TEST(SendQueueTest, RewindWritesTheUnacknowledgedAgainInOrderBeforeNewBatches) {
  SendQueue q(/*cap_bytes=*/1 << 20, /*retain=*/true);
  for (int i = 0; i < 5; ++i) q.Push(Batch(5));
  for (int i = 0; i < 4; ++i) {
    q.Front();
    q.PopSent();
  }  // 0-3 written, the fifth waits unnumbered
  q.Acknowledge(1);
  q.Rewind(2);  // a restarted learner holds 0 and 1 only
  EXPECT_EQ(q.unacked(), 0u);
  EXPECT_EQ(q.counters().transitions_resent, 10u);
  EXPECT_EQ(q.counters().transitions_sent, 10u);  // distinct transitions written
  EXPECT_EQ(q.unacked_from(), 2u);
  std::vector<uint64_t> order;
  while (!q.empty()) {
    order.push_back(q.Front().sequence);
    q.PopSent();
  }
  EXPECT_EQ(order, (std::vector<uint64_t>{2, 3, 4}));
  EXPECT_EQ(q.counters().transitions_sent, 25u);
}

TEST(SendQueueTest, AFullWindowLetsTheOldestGoAndCountsThem) {
  SendQueue q(/*cap_bytes=*/800, /*retain=*/true);
  for (int i = 0; i < 4; ++i) {
    q.Push(Batch(10));
    q.Front();
    q.PopSent();
  }
  EXPECT_EQ(q.unacked(), 2u);
  EXPECT_EQ(q.unacked_from(), 2u);  // 0 and 1 are no longer held
  EXPECT_EQ(q.counters().transitions_released, 20u);
}

}  // namespace
}  // namespace flotilla::dds
