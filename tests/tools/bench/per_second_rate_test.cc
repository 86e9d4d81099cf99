#include "tools/bench/per_second_rate.h"

#include <gtest/gtest.h>

namespace flotilla::tools {
namespace {

using std::chrono::milliseconds;

// Arrivals every 10 ms from t0 + from_ms to t0 + to_ms, n each.
void Stream(PerSecondRate* r, PerSecondRate::Clock::time_point t0, int from_ms, int to_ms,
            uint64_t n) {
  for (int t = from_ms; t < to_ms; t += 10) r->Add(t0 + milliseconds(t), n);
}

TEST(PerSecondRateTest, TheSteadyRateLeavesOutTheRampUpAndTheTailThatTheWholeWindowCounts) {
  PerSecondRate r;
  const auto t0 = PerSecondRate::Clock::time_point{} + std::chrono::hours(1);
  // One publisher from 0 s to 4 s, a second from 0.4 s to 4.4 s: both stream in seconds
  // 1-3, at 200 arrivals a second each.
  Stream(&r, t0, 0, 4000, 2);
  Stream(&r, t0, 400, 4400, 2);
  EXPECT_EQ(r.steady_seconds(), 3u);
  ASSERT_TRUE(r.SteadyPerSecond().has_value());
  EXPECT_DOUBLE_EQ(*r.SteadyPerSecond(), 400.0);
  // 1,600 arrivals over 4.39 s: the start and the end at one publisher's rate pull it down.
  EXPECT_NEAR(r.WholeWindowPerSecond(), 1600 / 4.39, 1e-6);
  EXPECT_LT(r.WholeWindowPerSecond(), 0.95 * *r.SteadyPerSecond());
}

TEST(PerSecondRateTest, TheMedianIsNotMovedByOneSlowSecond) {
  PerSecondRate r;
  const auto t0 = PerSecondRate::Clock::time_point{} + std::chrono::hours(1);
  Stream(&r, t0, 0, 1000, 1);
  Stream(&r, t0, 1000, 2000, 5);  // second 1: 500
  Stream(&r, t0, 2000, 3000, 1);  // second 2: 100 (the box was busy)
  Stream(&r, t0, 3000, 4000, 6);  // second 3: 600
  Stream(&r, t0, 4000, 5010, 5);  // second 4: 500, then a last arrival at 5.0 s
  EXPECT_EQ(r.steady_seconds(), 4u);
  EXPECT_DOUBLE_EQ(*r.SteadyPerSecond(), 500.0);  // median of 100, 500, 500, 600
}

TEST(PerSecondRateTest, UnderTwoSecondsThereIsNoSteadySecond) {
  PerSecondRate r;
  EXPECT_FALSE(r.SteadyPerSecond().has_value());
  EXPECT_EQ(r.WholeWindowPerSecond(), 0.0);
  const auto t0 = PerSecondRate::Clock::time_point{} + std::chrono::hours(1);
  Stream(&r, t0, 0, 1900, 1);
  EXPECT_EQ(r.steady_seconds(), 0u);
  EXPECT_FALSE(r.SteadyPerSecond().has_value());
  EXPECT_GT(r.WholeWindowPerSecond(), 0.0);
}

}  // namespace
}  // namespace flotilla::tools
