#include "sim/comm_graph.h"

namespace flotilla::sim {

void CommGraph::Build(const Vec2* pos, int n, float rho_c) {
  const float r2 = rho_c * rho_c;
  for (int i = 0; i < n; ++i) adjacency[i] = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (Norm2(pos[i] - pos[j]) <= r2) {
        adjacency[i] |= 1u << j;
        adjacency[j] |= 1u << i;
      }
    }
  }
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
