#pragma once

#include <cstdint>

#include "sim/vec2.h"

namespace flotilla::sim {

// The fleet's communication graph: an edge joins two USVs within rho_c of each other.
// Adjacency is a bitmask per USV (K <= 16), so components cost a few word operations.
struct CommGraph {
  uint32_t adjacency[32] = {};
  int num_components = 0;
  uint32_t largest = 0;  // members of the largest component (ties: the one with the lowest index)

  // Builds the graph for n <= 32 positions.
  void Build(const Vec2* pos, int n, float rho_c);
  bool connected() const { return num_components <= 1; }
  bool InLargest(int i) const { return (largest >> i) & 1u; }
};

}  // namespace flotilla::sim
