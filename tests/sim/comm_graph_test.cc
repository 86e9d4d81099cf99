#include "sim/comm_graph.h"

#include <gtest/gtest.h>

namespace flotilla::sim {
namespace {

TEST(CommGraphTest, AChainWithinRangeIsConnected) {
  const Vec2 pos[] = {{0, 0}, {0.8f, 0}, {1.6f, 0}};
  CommGraph g;
  g.Build(pos, 3, 0.9f);
  EXPECT_TRUE(g.connected());
  EXPECT_EQ(g.adjacency[0], 0b010u);  // 0 and 2 are 1.6 apart: linked only through 1
  EXPECT_EQ(g.adjacency[1], 0b101u);
  EXPECT_EQ(g.largest, 0b111u);
}

TEST(CommGraphTest, TwoFarPairsAreTwoComponentsAndTheTieGoesToTheLowerIndex) {
  const Vec2 pos[] = {{-2, 0}, {2, 0}, {-2, 0.5f}, {2, 0.5f}};
  CommGraph g;
  g.Build(pos, 4, 0.9f);
  EXPECT_FALSE(g.connected());
  EXPECT_EQ(g.num_components, 2);
  EXPECT_EQ(g.largest, 0b0101u);
  EXPECT_TRUE(g.InLargest(2));
  EXPECT_FALSE(g.InLargest(1));
}

TEST(CommGraphTest, ALinkAtExactlyRhoCounts) {
  const Vec2 pos[] = {{0, 0}, {0.5f, 0}};
  CommGraph g;
  g.Build(pos, 2, 0.5f);
  EXPECT_TRUE(g.connected());
}

TEST(CommGraphTest, TheLargestComponentWinsOverASingleton) {
  const Vec2 pos[] = {{5, 5}, {0, 0}, {0.1f, 0}, {0.2f, 0}};
  CommGraph g;
  g.Build(pos, 4, 0.9f);
  EXPECT_EQ(g.largest, 0b1110u);
  EXPECT_FALSE(g.InLargest(0));
}

}  // namespace
}  // namespace flotilla::sim
