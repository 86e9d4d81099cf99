#include "sim/comm_graph.h"

#include "sim/fixed_count.h"

namespace flotilla::sim {
namespace {

template <class N>
void BuildRows(N fixed, const Vec2* pos, int runtime_n, float r2, uint32_t* adjacency) {
  const int n = Count(fixed, runtime_n);
  // Each pair once, without a branch (in range or not is a coin toss the predictor loses),
  // into the upper triangle; then each row adds its column of it. Every row is built in a
  // register: or-ing pair by pair into the array made each pair wait on the last store.
  uint32_t upper[32];
  for (int i = 0; i < n; ++i) {
    uint32_t row = 0;
    for (int j = i + 1; j < n; ++j) row |= (Norm2(pos[i] - pos[j]) <= r2 ? 1u : 0u) << j;
    upper[i] = row;
  }
  for (int i = 0; i < n; ++i) {
    uint32_t row = upper[i];
    for (int j = 0; j < i; ++j) row |= ((upper[j] >> i) & 1u) << j;
    adjacency[i] = row;
  }
}

}  // namespace

void CommGraph::Build(const Vec2* pos, int n, float rho_c) {
  const float r2 = rho_c * rho_c;
  WithFixedCount(n, [&](auto fixed) { BuildRows(fixed, pos, n, r2, adjacency); });
  const uint32_t all = n >= 32 ? 0xFFFFFFFFu : ((1u << n) - 1u);
  uint32_t unvisited = all;
  num_components = 0;
  largest = 0;
  int largest_size = 0;
  while (unvisited != 0) {
    const int seed = __builtin_ctz(unvisited);
    uint32_t component = 1u << seed;
    uint32_t frontier = component;
    int size = 0;  // each member leaves the frontier once (no popcount: not in baseline x86-64)
    while (frontier != 0) {
      const int k = __builtin_ctz(frontier);
      frontier &= frontier - 1;
      ++size;
      const uint32_t fresh = adjacency[k] & ~component;
      component |= fresh;
      frontier |= fresh;
    }
    unvisited &= ~component;
    ++num_components;
    if (size > largest_size) {
      largest_size = size;
      largest = component;
    }
  }
}

}  // namespace flotilla::sim
