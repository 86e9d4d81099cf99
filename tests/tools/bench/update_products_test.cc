#include "tools/bench/update_products.h"

#include <gtest/gtest.h>

namespace flotilla::tools {
namespace {

// The paper's networks at K = 3, obs 18: actor 18-64-64-2, critic 60-64-52-30-1.
std::vector<UpdateProduct> Paper(int64_t rows) {
  return UpdateProducts(3, 18, 2, {64, 64}, {64, 52, 30}, rows);
}

TEST(UpdateProductsTest, FlopsAreTheUpdatesMultiplyAddsCountedByHand) {
  // Per agent and row: actor a = 18*64 + 64*64 + 64*2 = 5376 (first layer 1152), critic
  // q = 60*64 + 64*52 + 52*30 + 30 = 8758 (first 3840); 4a - a1 + 6q - 2q1 + 2*2*64 = 65476
  // multiply-adds, 2 FLOP each, 3 agents, 1024 rows.
  EXPECT_DOUBLE_EQ(ProductFlops(Paper(1024)), 2.0 * 1024 * 3 * 65476);
}

TEST(UpdateProductsTest, EveryLayerGetsOneWeightGradientPerAgent) {
  int64_t weight_gradients = 0;
  for (const UpdateProduct& p : Paper(512)) {
    if (!p.trans_a) continue;
    weight_gradients += p.count;
    EXPECT_EQ(p.k, 512);  // over the batch's rows
    EXPECT_TRUE(p.accumulate);
  }
  EXPECT_EQ(weight_gradients, 3 * (3 + 4));  // 3 agents, 3 actor and 4 critic layers
}

TEST(UpdateProductsTest, TheCriticSeesEveryAgentsObservationAndAction) {
  const std::vector<UpdateProduct> p = UpdateProducts(5, 10, 3, {32}, {16}, 8);
  bool found = false;
  for (const UpdateProduct& q : p) found |= !q.trans_a && q.k == 5 * (10 + 3) && q.n == 16;
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace flotilla::tools
