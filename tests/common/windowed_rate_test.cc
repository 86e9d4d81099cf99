#include "common/windowed_rate.h"

#include <gtest/gtest.h>

#include <chrono>

namespace flotilla {
namespace {

using Clock = WindowedRate::Clock;
using std::chrono::milliseconds;

// A source like a throttled actor: 9,000 items in the first 300 ms of every 3 s, nothing in
// the rest (3,000 a second on average), reported once a second.
double BurstyTotal(int ms) {
  const int cycle = ms / 3000, in_cycle = ms % 3000;
  return 9000.0 * cycle + 9000.0 * std::min(in_cycle, 300) / 300.0;
}

TEST(WindowedRateTest, ABurstySourceReadsAsItsAverageNotAsZerosAndSpikes) {
  const Clock::time_point t0{};
  WindowedRate rate(t0);
  int zero_deltas = 0;
  double previous = 0;
  for (int s = 1; s <= 120; ++s) {
    const double total = BurstyTotal(s * 1000);
    rate.Add(t0 + milliseconds(s * 1000), total);
    zero_deltas += total == previous;
    previous = total;
    if (s >= 10) {
      // A 10-s window holds three or four bursts: 2,700-3,600 a second.
      EXPECT_NEAR(rate.PerSecond(), 3000, 610) << "at " << s << " s";
    }
  }
  EXPECT_GE(zero_deltas, 75);  // what a last-second delta shows two reports in three
  EXPECT_NEAR(rate.Average(), 3000, 0.01 * 3000);
  // A window of whole cycles reads the average exactly.
  WindowedRate cycles(t0, 0, 9);
  for (int s = 1; s <= 30; ++s) cycles.Add(t0 + milliseconds(s * 1000), BurstyTotal(s * 1000));
  EXPECT_DOUBLE_EQ(cycles.PerSecond(), 3000);
}

TEST(WindowedRateTest, SecondsThrottledGiveTheShareOfTimeThrottled) {
  const Clock::time_point t0{};
  WindowedRate share(t0);
  double throttled = 0;
  for (int s = 1; s <= 40; ++s) {
    throttled += s <= 20 ? 0.9 : 0.1;  // 90 % of each second, then 10 %
    share.Add(t0 + milliseconds(s * 1000), throttled);
  }
  EXPECT_NEAR(share.PerSecond(), 0.1, 1e-9);  // the last 10 s
  EXPECT_NEAR(share.Average(), 0.5, 1e-9);    // since the start
}

TEST(WindowedRateTest, BeforeAWindowHasPassedItIsTheRateSinceTheStart) {
  const Clock::time_point t0{};
  WindowedRate rate(t0, /*start_total=*/500);
  EXPECT_EQ(rate.PerSecond(), 0);
  EXPECT_EQ(rate.Average(), 0);
  rate.Add(t0 + milliseconds(2000), 1500);
  EXPECT_DOUBLE_EQ(rate.PerSecond(), 500);
  EXPECT_DOUBLE_EQ(rate.Average(), 500);
  rate.Add(t0 + milliseconds(1000), 1600);  // a clock that went back counts as no time
  EXPECT_DOUBLE_EQ(rate.PerSecond(), 550);
}

}  // namespace
}  // namespace flotilla
