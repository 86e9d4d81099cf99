#include "sim/assignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <vector>

#include "common/rng.h"

namespace flotilla::sim {
namespace {

float Cost(const std::vector<float>& c, int n, const std::vector<int>& perm) {
  float total = 0;
  for (int i = 0; i < n; ++i) total += c[i * n + perm[i]];
  return total;
}

float BruteForce(const std::vector<float>& c, int n) {
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  float best = INFINITY;
  do best = std::min(best, Cost(c, n, perm));
  while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

bool IsPermutation(const std::vector<int>& m) {
  std::vector<int> s = m;
  std::sort(s.begin(), s.end());
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != static_cast<int>(i)) return false;
  }
  return true;
}

TEST(AssignmentTest, MatchesBruteForceOnRandomInstancesUpToSeven) {
  Rng rng(2024, 0);
  for (int n = 1; n <= 7; ++n) {
    for (int trial = 0; trial < 60; ++trial) {
      std::vector<float> cost(n * n);
      for (float& c : cost) c = rng.Uniform(0.0f, 3.0f);
      std::vector<int> match(n);
      const float total = Assignment::Solve(cost.data(), n, match.data());
      ASSERT_TRUE(IsPermutation(match));
      EXPECT_NEAR(total, Cost(cost, n, match), 1e-5f);
      EXPECT_NEAR(total, BruteForce(cost, n), 1e-4f) << "n=" << n << " trial=" << trial;
    }
  }
}

TEST(AssignmentTest, FindsAHiddenZeroCostMatchingAtSixteen) {
  Rng rng(5, 0);
  const int n = 16;
  std::vector<int> hidden(n);
  std::iota(hidden.begin(), hidden.end(), 0);
  for (int i = n - 1; i > 0; --i) std::swap(hidden[i], hidden[rng.Below(i + 1)]);
  std::vector<float> cost(n * n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) cost[i * n + j] = j == hidden[i] ? 0.0f : rng.Uniform(0.5f, 2.0f);
  }
  std::vector<int> match(n);
  EXPECT_FLOAT_EQ(Assignment::Solve(cost.data(), n, match.data()), 0.0f);
  EXPECT_EQ(match, hidden);
}

TEST(AssignmentTest, BeatsEveryRandomPermutationAtSixteen) {
  Rng rng(6, 0);
  const int n = 16;
  std::vector<float> cost(n * n);
  for (float& c : cost) c = rng.Uniform(0.0f, 1.0f);
  std::vector<int> match(n);
  const float best = Assignment::Solve(cost.data(), n, match.data());
  ASSERT_TRUE(IsPermutation(match));
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  for (int trial = 0; trial < 2000; ++trial) {
    for (int i = n - 1; i > 0; --i) std::swap(perm[i], perm[rng.Below(i + 1)]);
    EXPECT_LE(best, Cost(cost, n, perm) + 1e-5f);
  }
}

TEST(AssignmentTest, SmallFleetsGetTheCheapestOfEveryMatching) {
  // n <= 4 is solved by enumeration, larger n by the Hungarian method: both exact.
  Rng rng(8, 0);
  for (int n = 1; n <= 5; ++n) {
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<float> cost(n * n);
      for (float& c : cost) c = rng.Uniform(0.0f, 2.0f);
      std::vector<int> match(n), perm(n);
      Assignment::Solve(cost.data(), n, match.data());
      ASSERT_TRUE(IsPermutation(match));
      std::iota(perm.begin(), perm.end(), 0);
      do {
        ASSERT_LE(Cost(cost, n, match), Cost(cost, n, perm) + 1e-6f) << "n " << n;
      } while (std::next_permutation(perm.begin(), perm.end()));
    }
  }
}

TEST(AssignmentTest, RejectsSizesOutsideItsWorkspace) {
  float c = 0;
  int m = 0;
  EXPECT_THROW(Assignment::Solve(&c, 0, &m), std::invalid_argument);
  EXPECT_THROW(Assignment::Solve(&c, Assignment::kMaxSize + 1, &m), std::invalid_argument);
}

}  // namespace
}  // namespace flotilla::sim
