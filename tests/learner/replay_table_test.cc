#include "learner/replay_table.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

#include "common/parallel_for.h"
#include "tests/support/dds_test_support.h"

namespace flotilla::learner {
namespace {

const EnvSpec kShape{2, 3, 2};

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

// The trainers' pool copies the drawn rows; the batch is the one a lone thread draws.
TEST(ReplayTableTest, APoolCopiesTheSameRowsAsTheCallingThreadAlone) {
  ReplayTable alone(kShape, 500, 4), pooled(kShape, 500, 4);
  InsertIndexed(alone, 0, 300);
  InsertIndexed(pooled, 0, 300);
  ParallelFor pool(3);
  for (int round = 0; round < 3; ++round) {
    Batch a(257), p(257);  // not a multiple of the threads
    alone.Sample(257, a.buffers());
    pooled.Sample(257, p.buffers(), &pool);
    EXPECT_EQ(a.obs, p.obs);
    EXPECT_EQ(a.act, p.act);
    EXPECT_EQ(a.rew, p.rew);
    EXPECT_EQ(a.next, p.next);
    EXPECT_EQ(a.term, p.term);
    EXPECT_EQ(a.version, p.version);
    EXPECT_EQ(a.actor, p.actor);
  }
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

// Saves `t` to dir/replay.bin and returns the path.
std::string SaveTable(const ReplayTable& t, const std::string& dir) {
  const std::string path = dir + "/replay.bin";
  AtomicFile f(path);
  t.Save(f);
  EXPECT_TRUE(f.Commit().ok());
  return path;
}

TEST(ReplayTableTest, ALoadedTableInsertsEvictsAndSamplesExactlyAsTheSavedOne) {
  testing::TempDir dir;
  for (int filled : {7, 25}) {  // part-filled, and wrapped around
    ReplayTable a(kShape, 10, 4);
    InsertIndexed(a, 0, filled, 3);
    Batch warm(5);
    a.Sample(5, warm.buffers());  // the sampling stream has moved on
    auto b = ReplayTable::Load(SaveTable(a, dir.path()), kShape, 10);
    ASSERT_TRUE(b.ok()) << b.status().message();
    ReplayTable& c = *b.value();
    EXPECT_EQ(c.size(), a.size());
    EXPECT_EQ(c.inserted(), a.inserted());
    InsertIndexed(a, 100, 4, 5);
    InsertIndexed(c, 100, 4, 5);
    Batch x(64), y(64);
    a.Sample(64, x.buffers());
    c.Sample(64, y.buffers());
    EXPECT_EQ(x.obs, y.obs);
    EXPECT_EQ(x.act, y.act);
    EXPECT_EQ(x.rew, y.rew);
    EXPECT_EQ(x.next, y.next);
    EXPECT_EQ(x.term, y.term);
    EXPECT_EQ(x.version, y.version);
    EXPECT_EQ(x.actor, y.actor);
  }
}

TEST(ReplayTableTest, ATruncatedOrMismatchedReplayFileIsRefusedNamingIt) {
  testing::TempDir dir;
  ReplayTable a(kShape, 10, 4);
  InsertIndexed(a, 0, 6);
  const std::string path = SaveTable(a, dir.path());
  auto other_shape = ReplayTable::Load(path, {2, 4, 2}, 10);
  ASSERT_FALSE(other_shape.ok());
  EXPECT_NE(other_shape.status().message().find(path), std::string::npos);
  EXPECT_NE(other_shape.status().message().find("obs 3"), std::string::npos)
      << other_shape.status().message();
  EXPECT_FALSE(ReplayTable::Load(path, kShape, 11).ok());

  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_TRUE(WriteFileAtomically(path, bytes.substr(0, bytes.size() - 9)).ok());
  auto truncated = ReplayTable::Load(path, kShape, 10);
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.status().message().find("truncated"), std::string::npos)
      << truncated.status().message();
  ASSERT_TRUE(WriteFileAtomically(path, "garbage, not a replay table").ok());
  EXPECT_FALSE(ReplayTable::Load(path, kShape, 10).ok());
  EXPECT_FALSE(ReplayTable::Load(dir.path() + "/missing.bin", kShape, 10).ok());
}

}  // namespace
}  // namespace flotilla::learner
