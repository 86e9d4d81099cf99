#include "actor/exploration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace flotilla::actor {
namespace {

TEST(ExplorationTest, WarmUpIgnoresThePolicyAndIsUniform) {
  Exploration x({/*warmup_steps=*/100, 0.3f, 0.05f, 1000}, /*seed=*/1);
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    float a = 0.9f;
    x.Apply(/*env_step=*/50, &a, 1);
    ASSERT_GE(a, -1.0f);
    ASSERT_LE(a, 1.0f);
    sum += a;
    sum2 += a * a;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.02);
  EXPECT_NEAR(sum2 / n, 1.0 / 3.0, 0.02);  // variance of U(-1, 1)
}

TEST(ExplorationTest, NoiseDecaysLinearlyToItsFloorAndIsClipped) {
  Exploration x({100, 0.3f, 0.05f, 1000}, 1);
  EXPECT_FLOAT_EQ(x.sigma(100), 0.3f);
  EXPECT_FLOAT_EQ(x.sigma(600), 0.175f);
  EXPECT_FLOAT_EQ(x.sigma(5000), 0.05f);
  std::vector<float> a(10000, 0.99f);
  x.Apply(100, a.data(), static_cast<int>(a.size()));
  double mean = 0;
  for (float v : a) {
    EXPECT_LE(v, 1.0f);
    mean += v;
  }
  EXPECT_LT(mean / a.size(), 0.99);  // noise pushed some down; clipping held the rest
}

TEST(ExplorationTest, SameSeedSameNoise) {
  Exploration a({0, 0.3f, 0.3f, 0}, 7), b({0, 0.3f, 0.3f, 0}, 7);
  for (int i = 0; i < 100; ++i) {
    float x = 0, y = 0;
    a.Apply(i, &x, 1);
    b.Apply(i, &y, 1);
    EXPECT_EQ(x, y);
  }
}

}  // namespace
}  // namespace flotilla::actor
