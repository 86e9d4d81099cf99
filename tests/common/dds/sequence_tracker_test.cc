#include "common/dds/sequence_tracker.h"

#include <gtest/gtest.h>

namespace flotilla::dds {
namespace {

const auto kNow = std::chrono::steady_clock::time_point{};

// A sender without incarnations (0), as hand-made test batches are.
void See(SequenceTracker* t, uint32_t actor, uint64_t seq, uint32_t count = 1) {
  t->Observe(actor, 0, seq, 0, count, 0, kNow);
}

TEST(SequenceTrackerTest, ConsecutiveBatchesHaveNoGaps) {
  SequenceTracker t;
  for (uint64_t s = 0; s < 5; ++s) See(&t, 1, s, 10);
  EXPECT_EQ(t.counts().gaps, 0u);
  EXPECT_EQ(t.counts().out_of_order, 0u);
  ASSERT_EQ(t.actors().size(), 1u);
  EXPECT_EQ(t.actors()[0].transitions, 50u);
  EXPECT_EQ(t.actors()[0].next_sequence, 5u);
  EXPECT_EQ(t.actors()[0].contiguous(), 5u);
}

TEST(SequenceTrackerTest, AJumpCountsTheMissingBatchesAsGaps) {
  SequenceTracker t;
  See(&t, 1, 0);
  See(&t, 1, 4);  // 1, 2, 3 missing
  EXPECT_EQ(t.counts().gaps, 3u);
  EXPECT_EQ(t.actors()[0].gaps, 3u);
  EXPECT_EQ(t.actors()[0].contiguous(), 1u);  // acknowledged: 0 only
}

TEST(SequenceTrackerTest, ADuplicateIsNotWantedAndDoesNotMakeAGapLater) {
  SequenceTracker t;
  for (uint64_t s = 0; s < 3; ++s) See(&t, 1, s);
  EXPECT_FALSE(t.Wanted(1, 0, 1));
  EXPECT_TRUE(t.Wanted(1, 0, 3));
  See(&t, 1, 1);  // an old batch again
  See(&t, 1, 3);  // the stream goes on where it was
  EXPECT_EQ(t.counts().out_of_order, 1u);
  EXPECT_EQ(t.counts().gaps, 0u);
}

TEST(SequenceTrackerTest, ARestartedActorStartsAgainFromZeroWithoutAGap) {
  SequenceTracker t;
  for (uint64_t s = 0; s < 10; ++s) See(&t, 1, s);
  t.MarkGone(1);
  EXPECT_EQ(t.counts().actors_alive, 0);
  EXPECT_EQ(t.counts().actors_gone, 1);
  See(&t, 1, 0);  // the new process numbers from 0
  See(&t, 1, 1);
  EXPECT_EQ(t.counts().gaps, 0u);
  EXPECT_EQ(t.counts().out_of_order, 0u);
  EXPECT_EQ(t.counts().actors_alive, 1);
  EXPECT_EQ(t.counts().actors_gone, 0);
}

TEST(SequenceTrackerTest, AnActorFirstSeenMidStreamHasNoGap) {
  SequenceTracker t;
  See(&t, 7, 1000);
  See(&t, 2, 5);
  EXPECT_EQ(t.counts().gaps, 0u);
  EXPECT_EQ(t.counts().actors_alive, 2);
}

TEST(SequenceTrackerTest, EachIncarnationIsALifeOfItsOwn) {
  SequenceTracker t;
  for (uint64_t s = 0; s < 4; ++s) t.Observe(1, 11, s, 0, 2, 0, kNow);
  t.MarkGone(1);  // killed
  for (uint64_t s = 0; s < 2; ++s) t.Observe(1, 22, s, 0, 2, 0, kNow);
  ASSERT_EQ(t.actors().size(), 1u);
  EXPECT_EQ(t.actors()[0].incarnation, 22u);
  EXPECT_EQ(t.counts().actors_alive, 1);
  EXPECT_EQ(t.counts().actors_gone, 0);
  const std::vector<ActorRecord> ledger = t.ledger();
  ASSERT_EQ(ledger.size(), 2u);
  EXPECT_EQ(ledger[0].transitions, 8u);
  EXPECT_EQ(ledger[1].transitions, 4u);
  EXPECT_EQ(t.counts().gaps, 0u);
}

TEST(SequenceTrackerTest, BatchesWrittenAgainAfterARestartFillTheGapsTheyLeft) {
  SequenceTracker t;
  // A resumed learner: its first batch of this life is 5, and the actor still holds 3 on.
  t.Observe(1, 9, 5, /*unacked_from=*/3, 1, 0, kNow);
  EXPECT_EQ(t.counts().gaps, 2u);
  EXPECT_EQ(t.actors()[0].contiguous(), 3u);
  EXPECT_TRUE(t.Wanted(1, 9, 3));
  t.Observe(1, 9, 3, 3, 1, 0, kNow);
  t.Observe(1, 9, 4, 3, 1, 0, kNow);
  EXPECT_FALSE(t.Wanted(1, 9, 4));
  EXPECT_EQ(t.counts().gaps, 0u);
  EXPECT_EQ(t.counts().refilled, 2u);
  EXPECT_EQ(t.actors()[0].contiguous(), 6u);
}

TEST(SequenceTrackerTest, NumbersTheActorGaveUpStayGapsAndNoLongerHoldTheAcknowledgementBack) {
  SequenceTracker t;
  t.Observe(1, 9, 0, 0, 1, 0, kNow);
  t.Observe(1, 9, 3, 0, 1, 0, kNow);  // 1 and 2 missing
  EXPECT_EQ(t.actors()[0].contiguous(), 1u);
  t.Observe(1, 9, 4, /*unacked_from=*/3, 1, 0, kNow);  // the actor let 1 and 2 go
  EXPECT_EQ(t.actors()[0].contiguous(), 5u);
  EXPECT_EQ(t.counts().gaps, 2u);
}

TEST(SequenceTrackerTest, ARestoredLedgerRecognisesWhatItHeldAndCountsNoActorYet) {
  SequenceTracker first;
  for (uint64_t s = 0; s < 6; ++s) first.Observe(3, 5, s, 0, 1, 0, kNow);
  SequenceTracker t(first.ledger());
  EXPECT_EQ(t.counts().actors_alive, 0);
  EXPECT_FALSE(t.Wanted(3, 5, 2));
  EXPECT_TRUE(t.Wanted(3, 5, 6));
  t.Observe(3, 5, 6, 4, 1, 0, kNow);
  EXPECT_EQ(t.counts().actors_alive, 1);
  EXPECT_EQ(t.counts().actors_gone, 0);
  EXPECT_EQ(t.actors()[0].transitions, 7u);
  EXPECT_EQ(t.counts().gaps, 0u);
}

}  // namespace
}  // namespace flotilla::dds
