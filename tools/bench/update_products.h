#pragma once

#include <cstdint>
#include <vector>

namespace flotilla::tools {

// One matrix product of a MADDPG update as the trainer's passes make it (learner/mlp_pass.h),
// row-major: C [m][n] (+)= op(A) . B with op(A) [m][k], A stored [k][m] when trans_a.
struct UpdateProduct {
  bool trans_a = false;
  int64_t m = 0, n = 0, k = 0;
  bool accumulate = false;
  int64_t count = 0;  // how many of it one update makes (every agent, every pass)
};

// The shapes of one update on `rows` rows: per agent the target actor, the target critic, the
// critic's forward and backward (weight gradients, and input gradients above its first
// layer), the actor's forward, the critic again through it (input gradients only) and the
// actor's backward, with the own-action term of the critic's first layer forward and back.
// The critic is centralised: its input is every agent's observation and action.
std::vector<UpdateProduct> UpdateProducts(int64_t agents, int64_t obs, int64_t actions,
                                          const std::vector<int64_t>& actor_hidden,
                                          const std::vector<int64_t>& critic_hidden, int64_t rows);

// 2 FLOP per multiply-add, over every product and its count.
double ProductFlops(const std::vector<UpdateProduct>& products);

}  // namespace flotilla::tools
