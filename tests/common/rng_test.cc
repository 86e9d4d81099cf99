#include "common/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "common/rng_streams.h"

namespace flotilla {
namespace {

TEST(RngTest, SameSeedAndStreamGiveTheSameSequence) {
  Rng a(42, 3), b(42, 3), c(42, 4);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const uint32_t x = a.NextU32();
    EXPECT_EQ(x, b.NextU32());
    differs |= x != c.NextU32();
  }
  EXPECT_TRUE(differs);
}

TEST(RngTest, UniformAndNormalHaveTheRightMoments) {
  Rng rng(7, 0);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0;
  float lo = 1, hi = 0;
  for (int i = 0; i < n; ++i) {
    const float u = rng.Uniform();
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    su += u;
    const float z = rng.Normal();
    sn += z;
    sn2 += z * z;
  }
  EXPECT_GE(lo, 0.0f);
  EXPECT_LT(hi, 1.0f);
  EXPECT_NEAR(su / n, 0.5, 0.005);
  EXPECT_NEAR(sn / n, 0.0, 0.01);
  EXPECT_NEAR(sn2 / n, 1.0, 0.02);
}

TEST(RngTest, ARestoredStateContinuesTheSameStream) {
  Rng a(5, 2);
  for (int i = 0; i < 17; ++i) a.NextU32();
  Rng b(99, 0);
  b.SetState(a.state());
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.NextU32(), b.NextU32()) << i;
}

TEST(RngTest, BelowStaysInRange) {
  Rng rng(1, 1);
  int counts[5] = {};
  for (int i = 0; i < 50000; ++i) ++counts[rng.Below(5)];
  for (int c : counts) EXPECT_NEAR(c, 10000, 600);
}

// No two named streams share an id, and none falls into the ranges entities index into
// (envs, agents' networks), so no two users draw the same numbers from one seed.
TEST(RngStreamsTest, NamedStreamsAreDistinctAndOutsideTheIndexedRanges) {
  const uint64_t named[] = {rng_stream::kExploration,  rng_stream::kRandomController,
                            rng_stream::kRandomPolicy, rng_stream::kReplaySampling,
                            rng_stream::kBenchActions, rng_stream::kBenchData,
                            rng_stream::kBootstrap};
  std::set<uint64_t> seen;
  for (uint64_t s : named) {
    EXPECT_TRUE(seen.insert(s).second) << s;
    EXPECT_GE(s, 2 * rng_stream::kIndexRange) << s;
  }
  EXPECT_LT(rng_stream::Env(rng_stream::kIndexRange - 1), rng_stream::NetworkInit(0));
  EXPECT_LT(rng_stream::NetworkInit(rng_stream::kIndexRange - 1), rng_stream::kExploration);
}

}  // namespace
}  // namespace flotilla
