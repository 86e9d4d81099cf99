#include "actor/transition_batcher.h"

#include <gtest/gtest.h>

namespace flotilla::actor {
namespace {

TEST(TransitionBatcherTest, FillsBatchesInOrderAndClosesOnANewPolicyVersion) {
  const EnvSpec shape{2, 3, 2};
  TransitionBatcher b(shape, 2);
  const float obs[6] = {1, 2, 3, 4, 5, 6}, next[6] = {7, 8, 9, 10, 11, 12};
  const float act[4] = {0.1f, 0.2f, 0.3f, 0.4f}, rew[2] = {1, -1};
  EXPECT_FALSE(b.Add(obs, act, rew, next, false, false, 0));
  EXPECT_TRUE(b.Add(next, act, rew, obs, true, false, 0));
  dds::OwnedBatch full = b.Take();
  EXPECT_EQ(full.count, 2u);
  EXPECT_EQ(full.obs[6], 7.0f);  // second transition starts after K * obs_dim floats
  EXPECT_EQ(full.terminal, (std::vector<uint8_t>{0, 0, 1, 1}));
  EXPECT_EQ(full.bytes(), 2 * dds::TransitionBytes(shape));
  // The sealed checksum is the one the ingest recomputes from the sample.
  flotilla_msg_TransitionBatch m{};
  dds::ViewAsSample(full, &m);
  EXPECT_EQ(full.checksum, dds::PayloadChecksum(m));
  b.Add(obs, act, rew, next, false, false, 0);
  EXPECT_TRUE(b.must_close(5));
  EXPECT_FALSE(b.must_close(0));
  EXPECT_EQ(b.Take().count, 1u);
  EXPECT_TRUE(b.empty());
}

TEST(TransitionBatcherTest, PerBatchFollowsTheTargetPayload) {
  const EnvSpec shape{3, 18, 2};
  EXPECT_EQ(dds::TransitionBytes(shape), 3u * (36 + 2 + 1) * 4 + 6);
  EXPECT_EQ(dds::TransitionsPerBatch(shape, 49152), 49152u / dds::TransitionBytes(shape));
  EXPECT_EQ(dds::TransitionsPerBatch(shape, 10), 1u);
}

}  // namespace
}  // namespace flotilla::actor
