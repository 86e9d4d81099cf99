#include "learner/rate_limiter.h"

#include <gtest/gtest.h>

#include <thread>

namespace flotilla::learner {
namespace {

using std::chrono::milliseconds;

TEST(RateLimiterTest, BlocksSamplesUntilMinSizeToSampleIsReached) {
  RateLimiter r({/*samples_per_insert=*/32, /*min_size_to_sample=*/3000, /*error_buffer=*/64},
                /*batch=*/32);
  r.Inserted(2999);
  EXPECT_FALSE(r.AwaitSample(milliseconds(0)));
  r.Inserted(1);
  EXPECT_TRUE(r.AwaitSample(milliseconds(0)));
}

TEST(RateLimiterTest, HoldsTheSamplerToSamplesPerInsert) {
  RateLimiter r({/*samples_per_insert=*/32, /*min_size_to_sample=*/100, /*error_buffer=*/64}, 32);
  r.Inserted(100);
  // diff starts at 100 * 32 = the target; the buffer allows 64 items = 2 batches beyond it.
  int batches = 0;
  while (r.AwaitSample(milliseconds(0))) {
    r.Sampled();
    ++batches;
  }
  EXPECT_EQ(batches, 2);
  r.Inserted(1);  // one more item pays for 32 sampled items: one batch
  EXPECT_TRUE(r.AwaitSample(milliseconds(0)));
  r.Sampled();
  EXPECT_FALSE(r.AwaitSample(milliseconds(0)));
}

TEST(RateLimiterTest, SaysAheadWhetherTheBatchAfterThePendingOnesCouldBeSampled) {
  RateLimiter r({/*samples_per_insert=*/32, /*min_size_to_sample=*/100, /*error_buffer=*/64}, 32);
  EXPECT_FALSE(r.CanSampleAfter(0));  // below min_size_to_sample
  r.Inserted(100);                    // room for 2 batches, as above
  EXPECT_TRUE(r.CanSampleAfter(0));
  EXPECT_TRUE(r.CanSampleAfter(1));
  EXPECT_FALSE(r.CanSampleAfter(2));
  r.Sampled();
  EXPECT_EQ(r.CanSampleAfter(0), r.AwaitSample(milliseconds(0)));
  EXPECT_FALSE(r.CanSampleAfter(1));
  r.Cancel();
  EXPECT_FALSE(r.CanSampleAfter(0));
}

TEST(RateLimiterTest, AsksInsertersToSlowDownWhenFarAhead) {
  RateLimiter r({/*samples_per_insert=*/1, /*min_size_to_sample=*/10, /*error_buffer=*/100}, 8);
  r.Inserted(110);
  EXPECT_FALSE(r.InsertsAhead());
  r.Inserted(1);
  EXPECT_TRUE(r.InsertsAhead());
  r.Sampled();
  EXPECT_FALSE(r.InsertsAhead());
}

TEST(RateLimiterTest, PacesTheInsertersToTheSamplingRateNearTheSlowDownLine) {
  // The slow-down line is at diff = 10 * 2 + 100 = 120; the pace zone is the 50 items below it.
  RateLimiterSettings o{/*samples_per_insert=*/2, /*min_size_to_sample=*/10,
                        /*error_buffer=*/100};
  o.pace = true;
  RateLimiter r(o, /*batch=*/8);
  r.Inserted(30);
  EXPECT_EQ(r.PaceInsertsPerS(100), 0) << "nothing sampled yet: insert at will";
  r.Sampled();  // diff = 30 * 2 - 8 = 52, 68 below the line
  EXPECT_EQ(r.PaceInsertsPerS(100), 0) << "more than half the buffer below the line";
  r.Inserted(9);  // diff 70, 50 below: 1.5 x the level rate (100 items/s / 2 per insert)
  EXPECT_DOUBLE_EQ(r.PaceInsertsPerS(100), 75);
  r.Inserted(12);  // diff 94, 26 below
  EXPECT_DOUBLE_EQ(r.PaceInsertsPerS(100), (0.5 + 26.0 / 50) * 50);
  r.Inserted(13);  // diff 120: at the line
  EXPECT_DOUBLE_EQ(r.PaceInsertsPerS(100), 25);
  r.Inserted(20);  // beyond it: slowed down, and the pace stays at its floor
  EXPECT_TRUE(r.InsertsAhead());
  EXPECT_DOUBLE_EQ(r.PaceInsertsPerS(100), 25);
  EXPECT_EQ(r.PaceInsertsPerS(0), 0) << "no sampling rate measured: no pace";
  o.pace = false;
  RateLimiter off(o, 8);
  off.Inserted(79);
  off.Sampled();
  EXPECT_EQ(off.PaceInsertsPerS(100), 0) << "pacing off";
}

// Both waits below have a 10 s deadline; ending within a fraction of it shows the wake-up
// came from Inserted()/Cancel(), not from the timeout (which gives the same answer). The other
// thread acts only once the sampler is inside AwaitSample's wait, so the wake-up path runs.
constexpr auto kDeadline = std::chrono::seconds(10);
constexpr auto kWellBefore = std::chrono::seconds(5);

// Returns once a thread waits in r.AwaitSample, or false after the deadline.
bool UntilASamplerWaits(const RateLimiter& r) {
  const auto until = std::chrono::steady_clock::now() + kDeadline;
  while (r.waiting() == 0) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::yield();
  }
  return true;
}

TEST(RateLimiterTest, WakesAWaitingSamplerWhenDataArrives) {
  RateLimiter r({1, 10, 16}, 8);
  bool saw_waiter = false;
  std::thread inserter([&] {
    saw_waiter = UntilASamplerWaits(r);
    r.Inserted(20);
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(r.AwaitSample(std::chrono::duration_cast<milliseconds>(kDeadline)));
  EXPECT_LT(std::chrono::steady_clock::now() - start, kWellBefore);
  inserter.join();
  EXPECT_TRUE(saw_waiter);
  EXPECT_EQ(r.waiting(), 0);
}

TEST(RateLimiterTest, CancelReleasesAWaitingSampler) {
  RateLimiter r({1, 10, 16}, 8);
  bool saw_waiter = false;
  std::thread canceller([&] {
    saw_waiter = UntilASamplerWaits(r);
    r.Cancel();
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(r.AwaitSample(std::chrono::duration_cast<milliseconds>(kDeadline)));
  EXPECT_LT(std::chrono::steady_clock::now() - start, kWellBefore);
  canceller.join();
  EXPECT_TRUE(saw_waiter);
}

TEST(RateLimiterTest, RejectsAConfigurationThatCanDeadlock) {
  const Status s = RateLimiter::Validate({/*samples_per_insert=*/32, 100, /*error_buffer=*/16}, 32);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("error_buffer"), std::string::npos);
  EXPECT_NE(s.message().find("deadlock"), std::string::npos);
  EXPECT_FALSE(RateLimiter::Validate({0, 100, 64}, 32).ok());
  EXPECT_THROW(RateLimiter({32, 100, 16}, 32), std::invalid_argument);
}

}  // namespace
}  // namespace flotilla::learner
