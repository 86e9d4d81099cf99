#include "learner/replay_table.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace flotilla::learner {
namespace {

const ReplayShape kShape{2, 3, 2};

// Inserts transitions whose every float equals their global index.
void InsertIndexed(ReplayTable& t, int first, int count, uint32_t actor = 1) {
  const size_t obs = count * 2 * 3, act = count * 2 * 2, ag = count * 2;
  std::vector<float> o(obs), a(act), r(ag), n(obs);
  std::vector<uint8_t> d(ag);
  for (int i = 0; i < count; ++i) {
    for (int j = 0; j < 6; ++j) o[i * 6 + j] = n[i * 6 + j] = static_cast<float>(first + i);
    for (int j = 0; j < 4; ++j) a[i * 4 + j] = static_cast<float>(first + i);
    for (int j = 0; j < 2; ++j) {
      r[i * 2 + j] = static_cast<float>(first + i);
      d[i * 2 + j] = (first + i) % 2;
    }
  }
  t.Insert({o.data(), a.data(), r.data(), n.data(), d.data(), count, static_cast<uint64_t>(first),
            actor});
}

struct Batch {
  explicit Batch(int b)
      : obs(b * 6), act(b * 4), rew(b * 2), next(b * 6), term(b * 2), version(b), actor(b) {}
  SampleBuffers buffers() {
    return {obs.data(),  act.data(),     rew.data(),  next.data(),
            term.data(), version.data(), actor.data()};
  }
  std::vector<float> obs, act, rew, next, term;
  std::vector<uint64_t> version;
  std::vector<uint32_t> actor;
};

TEST(ReplayTableTest, EvictsTheOldestBeyondCapacity) {
  ReplayTable t(kShape, /*capacity=*/10, /*seed=*/1);
  InsertIndexed(t, 0, 7);
  InsertIndexed(t, 7, 8);  // 15 inserted: 0..4 evicted
  EXPECT_EQ(t.size(), 10);
  EXPECT_EQ(t.inserted(), 15);
  Batch b(2000);
  t.Sample(2000, b.buffers());
  for (int i = 0; i < 2000; ++i) {
    const float v = b.obs[i * 6];
    EXPECT_GE(v, 5.0f);
    EXPECT_LE(v, 14.0f);
    // Every field of a sampled row belongs to the same transition.
    EXPECT_EQ(b.act[i * 4 + 3], v);
    EXPECT_EQ(b.rew[i * 2 + 1], v);
    EXPECT_EQ(b.next[i * 6 + 5], v);
    EXPECT_EQ(b.term[i * 2], static_cast<int>(v) % 2 == 1 ? 1.0f : 0.0f);
    EXPECT_EQ(b.version[i], static_cast<uint64_t>(v) < 7 ? 0u : 7u);
  }
}

TEST(ReplayTableTest, SamplesUniformly) {
  ReplayTable t(kShape, 20, 2);
  InsertIndexed(t, 0, 20);
  const int n = 100000;
  Batch b(n);
  t.Sample(n, b.buffers());
  std::vector<int> hits(20);
  for (int i = 0; i < n; ++i) ++hits[static_cast<int>(b.obs[i * 6])];
  double chi2 = 0;
  for (int h : hits) chi2 += (h - n / 20.0) * (h - n / 20.0) / (n / 20.0);
  EXPECT_LT(chi2, 43.8);  // 19 degrees of freedom, p = 0.001
}

TEST(ReplayTableTest, OneInserterAndOneSamplerCanRunTogether) {
  ReplayTable t(kShape, 1000, 3);
  InsertIndexed(t, 0, 1);
  std::thread inserter([&] {
    for (int i = 1; i < 2000; ++i) InsertIndexed(t, i, 1);
  });
  Batch b(64);
  for (int i = 0; i < 500; ++i) {
    t.Sample(64, b.buffers());
    for (int j = 0; j < 64; ++j) ASSERT_EQ(b.act[j * 4], b.obs[j * 6]);  // never torn
  }
  inserter.join();
  EXPECT_EQ(t.size(), 1000);
}

}  // namespace
}  // namespace flotilla::learner
