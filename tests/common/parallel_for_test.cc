#include "common/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <vector>

namespace flotilla {
namespace {

TEST(ParallelForTest, CoversEveryIndexExactlyOnceForAnyThreadCount) {
  for (int threads : {1, 2, 3, 7}) {
    ParallelFor pool(threads);
    for (size_t n : {0u, 1u, 5u, 1000u}) {
      std::vector<std::atomic<int>> hits(n);
      auto fn = [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) hits[i].fetch_add(1);
      };
      pool.Run(n, fn);
      for (size_t i = 0; i < n; ++i) EXPECT_EQ(hits[i].load(), 1) << "threads " << threads;
    }
  }
}

TEST(ParallelForTest, RunsManyRoundsBackToBack) {
  ParallelFor pool(2);
  std::atomic<long> sum{0};
  auto fn = [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) sum += static_cast<long>(i);
  };
  for (int round = 0; round < 2000; ++round) pool.Run(10, fn);
  EXPECT_EQ(sum.load(), 2000L * 45);
}

TEST(ParallelForTest, RejectsZeroThreads) { EXPECT_THROW(ParallelFor(0), std::invalid_argument); }

}  // namespace
}  // namespace flotilla
