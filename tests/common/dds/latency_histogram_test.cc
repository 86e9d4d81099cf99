#include "common/dds/latency_histogram.h"

#include <gtest/gtest.h>

#include <cmath>

namespace flotilla::dds {
namespace {

TEST(LatencyHistogramTest, CountsEachLatencyInTheFirstBucketThatHoldsIt) {
  LatencyHistogram h;
  h.Observe(0.0002);  // <= 0.5 ms
  h.Observe(0.0005);  // the bound itself belongs to its bucket
  h.Observe(0.003);   // (2, 5] ms
  h.Observe(7.0);     // above the last bound
  h.Observe(-0.1);    // a clock stepped back: counted as 0
  h.Observe(std::nan(""));
  EXPECT_EQ(h.counts[0], 4u);
  EXPECT_EQ(h.counts[3], 1u);
  EXPECT_EQ(h.counts.back(), 1u);
  EXPECT_EQ(h.total, 6u);
  EXPECT_NEAR(h.sum_s, 0.0002 + 0.0005 + 0.003 + 7.0, 1e-12);
}

}  // namespace
}  // namespace flotilla::dds
