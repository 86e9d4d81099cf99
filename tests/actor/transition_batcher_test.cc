#include "actor/transition_batcher.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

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
  // With 16 envs in turn, only 16 rows carry a next_obs: more rows fit the same payload.
  const size_t next = 3 * 18 * 4, rest = dds::TransitionBytes(shape) - next;
  auto payload = [&](size_t n) { return n * rest + 16 * next + (n + 7) / 8; };
  const uint32_t n = dds::TransitionsPerBatch(shape, 49152, 16);
  EXPECT_GT(n, dds::TransitionsPerBatch(shape, 49152));
  EXPECT_LE(payload(n), 49152u);
  EXPECT_GT(payload(n + 1), 49152u);
}

// Two envs in turn (K = 1, obs 2), three steps each; env 1's episode ends at its second
// step, so that row's next_obs (the terminal state) is not the next row's obs (a reset).
TEST(TransitionBatcherTest, ANextObsEqualToTheSameEnvsNextObsIsSentOnlyOnceAndRebuilt) {
  const EnvSpec shape{1, 2, 1};
  TransitionBatcher b(shape, 6, /*num_envs=*/2);
  const float states[2][4][2] = {{{0, 0}, {1, 1}, {2, 2}, {3, 3}},
                                 {{10, 10}, {11, 11}, {50, 50}, {13, 13}}};
  const float terminal_state[2] = {12, 12};
  const float act = 0.5f, rew = -1;
  std::vector<float> full_next;
  for (int step = 0; step < 3; ++step) {
    for (int env = 0; env < 2; ++env) {
      const bool ends = env == 1 && step == 1;
      const float* next = ends ? terminal_state : states[env][step + 1];
      full_next.insert(full_next.end(), next, next + 2);
      b.Add(states[env][step], &act, &rew, next, ends, false, 3);
    }
  }
  dds::OwnedBatch batch = b.Take();
  ASSERT_EQ(batch.count, 6u);
  // Rows 0-2 and 4's successors are in the batch except row 3's (its episode ended).
  EXPECT_EQ(batch.next_obs_rows, (std::vector<uint8_t>{0b111000}));
  EXPECT_EQ(batch.next_obs.size(), 3u * 2);
  EXPECT_EQ(batch.bytes(), dds::TransitionBytes(shape) * 6 - 3 * 2 * sizeof(float) + 1);
  std::string run = "r";
  flotilla_msg_TransitionBatch m{};
  dds::ViewAsSample(batch, &m);
  m.run = run.data();
  m.num_agents = 1;
  m.obs_dim = 2;
  m.action_dim = 1;
  ASSERT_FALSE(dds::ValidateBatch(m, run, shape).has_value());
  std::vector<float> scratch;
  const float* next = dds::NextObservations(m, &scratch);
  EXPECT_EQ(std::vector<float>(next, next + 12), full_next);
  // A row left out whose successor is not in the batch cannot be rebuilt: refused.
  batch.next_obs_rows[0] = 0b011000;
  batch.next_obs.resize(2 * 2);
  batch.Seal();
  dds::ViewAsSample(batch, &m);
  EXPECT_EQ(dds::ValidateBatch(m, run, shape), dds::RejectReason::kTruncated);
}

}  // namespace
}  // namespace flotilla::actor
