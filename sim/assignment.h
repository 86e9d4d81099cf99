#pragma once

namespace flotilla::sim {

// Minimum-cost perfect matching of n rows (USVs) to n columns (targets): every matching
// tried for n <= 4 (the paper's fleets; it was a fifth of a paper_4usv step), else the
// Hungarian method with potentials, O(n^3). Its workspace lives on the stack, so Solve() never
// allocates.
class Assignment {
 public:
  static constexpr int kMaxSize = 32;

  // cost is row-major n x n, 1 <= n <= kMaxSize. Writes row_to_col[n]; returns the total.
  static float Solve(const float* cost, int n, int* row_to_col);
};

}  // namespace flotilla::sim
