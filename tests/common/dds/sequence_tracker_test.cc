#include "common/dds/sequence_tracker.h"

#include <gtest/gtest.h>

namespace flotilla::dds {
namespace {

const auto kNow = std::chrono::steady_clock::time_point{};

TEST(SequenceTrackerTest, ConsecutiveBatchesHaveNoGaps) {
  SequenceTracker t;
  for (uint64_t s = 0; s < 5; ++s) t.Observe(1, s, 10, 0, kNow);
  EXPECT_EQ(t.counts().gaps, 0u);
  EXPECT_EQ(t.counts().out_of_order, 0u);
  ASSERT_EQ(t.actors().size(), 1u);
  EXPECT_EQ(t.actors()[0].transitions, 50u);
  EXPECT_EQ(t.actors()[0].next_sequence, 5u);
}

TEST(SequenceTrackerTest, AJumpCountsTheMissingBatchesAsGaps) {
  SequenceTracker t;
  t.Observe(1, 0, 1, 0, kNow);
  t.Observe(1, 4, 1, 0, kNow);  // 1, 2, 3 missing
  EXPECT_EQ(t.counts().gaps, 3u);
  EXPECT_EQ(t.actors()[0].gaps, 3u);
}

TEST(SequenceTrackerTest, ADuplicateIsOutOfOrderAndDoesNotMakeAGapLater) {
  SequenceTracker t;
  for (uint64_t s = 0; s < 3; ++s) t.Observe(1, s, 1, 0, kNow);
  t.Observe(1, 1, 1, 0, kNow);  // an old batch again
  t.Observe(1, 3, 1, 0, kNow);  // the stream goes on where it was
  EXPECT_EQ(t.counts().out_of_order, 1u);
  EXPECT_EQ(t.counts().gaps, 0u);
}

TEST(SequenceTrackerTest, ARestartedActorStartsAgainFromZeroWithoutAGap) {
  SequenceTracker t;
  for (uint64_t s = 0; s < 10; ++s) t.Observe(1, s, 1, 0, kNow);
  t.MarkGone(1);
  EXPECT_EQ(t.counts().actors_alive, 0);
  EXPECT_EQ(t.counts().actors_gone, 1);
  t.Observe(1, 0, 1, 0, kNow);  // the new process numbers from 0
  t.Observe(1, 1, 1, 0, kNow);
  EXPECT_EQ(t.counts().gaps, 0u);
  EXPECT_EQ(t.counts().out_of_order, 0u);
  EXPECT_EQ(t.counts().actors_alive, 1);
  EXPECT_EQ(t.counts().actors_gone, 0);
}

TEST(SequenceTrackerTest, AnActorFirstSeenMidStreamHasNoGap) {
  SequenceTracker t;
  t.Observe(7, 1000, 1, 3, kNow);
  t.Observe(2, 5, 1, 3, kNow);
  EXPECT_EQ(t.counts().gaps, 0u);
  EXPECT_EQ(t.counts().actors_alive, 2);
}

}  // namespace
}  // namespace flotilla::dds
