#include "learner/episode_assembler.h"

#include <gtest/gtest.h>

#include <chrono>
#include <vector>

namespace flotilla::learner {
namespace {

using std::chrono::milliseconds;

// One actor's stream of 1-agent, 1-dim transitions from `envs` envs, built step by step:
// obs = a running step index, reward = 1, episodes of `length` steps in every env
// (all envs start together, so episodes end together).
struct Stream {
  Stream(int envs_in, int length_in) : envs(envs_in), length(length_in) {}
  int envs;
  int length;
  uint32_t actor = 1;
  uint64_t sequence = 0;
  int step = 0;  // env steps so far
  std::vector<float> obs, actions, rewards;
  std::vector<uint8_t> terminal, truncated;
  uint32_t first_env = 0;

  // Adds `n` transitions (n need not be a multiple of envs) and returns them as a batch.
  StreamedBatch Next(int n, uint64_t version) {
    obs.clear(), actions.clear(), rewards.clear(), terminal.clear(), truncated.clear();
    first_env = static_cast<uint32_t>(added % envs);
    for (int t = 0; t < n; ++t, ++added) {
      const int env_step = static_cast<int>(added / envs);
      obs.push_back(static_cast<float>(env_step));
      actions.push_back(0.5f);
      rewards.push_back(1.0f);
      terminal.push_back(0);
      truncated.push_back((env_step + 1) % length == 0 ? 1 : 0);
    }
    StreamedBatch b;
    b.obs = obs.data();
    b.actions = actions.data();
    b.rewards = rewards.data();
    b.terminal = terminal.data();
    b.truncated = truncated.data();
    b.count = n;
    b.policy_version = version;
    b.actor_id = actor;
    b.sequence_number = sequence++;
    b.num_envs = static_cast<uint32_t>(envs);
    b.first_env = first_env;
    return b;
  }
  int64_t added = 0;
};

const EnvSpec kSpec{1, 1, 1};

TEST(EpisodeAssemblerTest, RebuildsEpisodesAcrossBatchesWithReturnsToGo) {
  EpisodeAssembler a(kSpec, 0.5);
  Stream s{2, 3};
  // The assembler cannot know that a stream begins at an episode start, so each env's first
  // episode counts as partial.
  a.Insert(s.Next(6, 0));  // episode 1 of both envs (3 steps each): partial
  EXPECT_EQ(a.counts().partial, 6u);
  a.Insert(s.Next(5, 0));  // batches split mid-step: env 0, 1, 0, 1, 0
  a.Insert(s.Next(1, 0));  // env 1
  std::optional<EpisodeBatch> b = a.Take(2, milliseconds(100));
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->episodes, 2);
  ASSERT_EQ(b->steps, 6);
  // Each episode: rewards 1, 1, 1 with gamma 0.5: returns 1.75, 1.5, 1.
  const std::vector<float> want = {1.75f, 1.5f, 1.0f, 1.75f, 1.5f, 1.0f};
  EXPECT_EQ(b->returns, want);
  EXPECT_EQ(b->obs, (std::vector<float>{3, 4, 5, 3, 4, 5}));  // env 0's episode, then env 1's
  EXPECT_DOUBLE_EQ(b->mean_return, 3.0);
  EXPECT_EQ(a.counts().used, 6u);
}

TEST(EpisodeAssemblerTest, DiscardsEpisodesOfAnOlderOrMixedVersionAndCountsThem) {
  EpisodeAssembler a(kSpec, 1.0);
  Stream s{1, 2};
  a.Insert(s.Next(2, 0));  // partial (start unseen)
  a.Insert(s.Next(2, 0));  // a complete episode of version 0, ready
  a.SetVersion(5);         // ... made stale by the new version
  EXPECT_EQ(a.counts().stale, 2u);
  a.Insert(s.Next(1, 0));  // one step of version 0 ...
  a.Insert(s.Next(1, 5));  // ... and one of version 5: mixed, stale
  EXPECT_EQ(a.counts().stale, 4u);
  EXPECT_FALSE(a.Take(1, milliseconds(10)).has_value());
  a.Insert(s.Next(2, 5));  // all of version 5
  std::optional<EpisodeBatch> b = a.Take(1, milliseconds(100));
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->version, 5u);
  EXPECT_EQ(b->steps, 2);
}

TEST(EpisodeAssemblerTest, ALostBatchDropsTheEpisodesOpenAcrossIt) {
  EpisodeAssembler a(kSpec, 1.0);
  Stream s{1, 4};
  a.Insert(s.Next(4, 0));  // partial: start unseen
  a.Insert(s.Next(2, 0));  // half an episode
  s.Next(1, 0);            // lost on the way (sequence number skipped)
  a.Insert(s.Next(1, 0));  // the episode's last step: cannot complete it
  EXPECT_FALSE(a.Take(1, milliseconds(10)).has_value());
  EXPECT_EQ(a.counts().partial, 4u + 2u + 1u);
  a.Insert(s.Next(4, 0));  // a whole episode after the gap
  EXPECT_TRUE(a.Take(1, milliseconds(100)).has_value());
}

TEST(EpisodeAssemblerTest, BatchesThatDoNotNameTheirEnvsAreCountedNotUsed) {
  EpisodeAssembler a(kSpec, 1.0);
  Stream s{1, 1};
  StreamedBatch b = s.Next(3, 0);
  b.num_envs = 0;
  a.Insert(b);
  EXPECT_EQ(a.counts().partial, 3u);
}

}  // namespace
}  // namespace flotilla::learner
