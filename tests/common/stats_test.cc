#include "common/stats.h"

#include <gtest/gtest.h>

#include <vector>

namespace flotilla {
namespace {

TEST(StatsTest, InterquartileMeanDropsAQuarterAtEachEnd) {
  EXPECT_DOUBLE_EQ(InterquartileMean({3}), 3);
  EXPECT_DOUBLE_EQ(InterquartileMean({1, 2, 3}), 2);                     // n < 4: nothing to drop
  EXPECT_DOUBLE_EQ(InterquartileMean({100, 1, 2, 3}), 2.5);              // drops 1 and 100
  EXPECT_DOUBLE_EQ(InterquartileMean({0, 0, 5, 6, 7, 8, 50, 90}), 6.5);  // drops two each end
}

TEST(StatsTest, TheBootstrapIntervalHoldsTheIqmAndIsReproducible) {
  const std::vector<double> v = {0.90, 0.95, 0.97, 0.99, 1.0};
  const Interval a = BootstrapIqmInterval(v, 0.95, 2000, 7);
  const Interval b = BootstrapIqmInterval(v, 0.95, 2000, 7);
  EXPECT_EQ(a.low, b.low);
  EXPECT_EQ(a.high, b.high);
  const double iqm = InterquartileMean(v);
  EXPECT_LE(a.low, iqm);
  EXPECT_GE(a.high, iqm);
  EXPECT_GE(a.low, 0.90);
  EXPECT_LE(a.high, 1.0);
  EXPECT_LT(a.low, a.high);
}

TEST(StatsTest, EqualValuesHaveAnIntervalOfZeroWidth) {
  const Interval i = BootstrapIqmInterval({0.5, 0.5, 0.5}, 0.95, 500, 1);
  EXPECT_DOUBLE_EQ(i.low, 0.5);
  EXPECT_DOUBLE_EQ(i.high, 0.5);
}

}  // namespace
}  // namespace flotilla
