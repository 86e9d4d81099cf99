#include "sim/assignment.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace flotilla::sim {
namespace {

// Every matching of n <= 4 rows (24 for n = 4): cheaper than the Hungarian method's
// bookkeeping at these sizes, and exact. Sums are in double, so the choice is the true
// optimum's, as the Hungarian method's is. The table lists the permutations of 1, then
// those of 2, 3 and 4 not listed yet, so the first n! rows are the permutations of n.
constexpr int kPermutations4[24][4] = {
    {0, 1, 2, 3}, {1, 0, 2, 3}, {0, 2, 1, 3}, {1, 2, 0, 3}, {2, 0, 1, 3}, {2, 1, 0, 3},
    {0, 1, 3, 2}, {0, 2, 3, 1}, {0, 3, 1, 2}, {0, 3, 2, 1}, {1, 0, 3, 2}, {1, 2, 3, 0},
    {1, 3, 0, 2}, {1, 3, 2, 0}, {2, 0, 3, 1}, {2, 1, 3, 0}, {2, 3, 0, 1}, {2, 3, 1, 0},
    {3, 0, 1, 2}, {3, 0, 2, 1}, {3, 1, 0, 2}, {3, 1, 2, 0}, {3, 2, 0, 1}, {3, 2, 1, 0}};
constexpr int kFactorial[5] = {1, 1, 2, 6, 24};

template <int N>
float SolveByEnumeration(const float* cost, int* row_to_col) {
  double best_total = std::numeric_limits<double>::infinity();
  int best = 0;
  for (int q = 0; q < kFactorial[N]; ++q) {
    const int* perm = kPermutations4[q];
    double total = 0;
    for (int i = 0; i < N; ++i) total += cost[i * N + perm[i]];
    if (total < best_total) {
      best_total = total;
      best = q;
    }
  }
  float out = 0.0f;
  for (int i = 0; i < N; ++i) {
    row_to_col[i] = kPermutations4[best][i];
    out += cost[i * N + row_to_col[i]];
  }
  return out;
}

}  // namespace

// Rows are added one at a time; each is connected by a shortest augmenting path over
// reduced costs (columns indexed from 1, column 0 is the virtual start).
float Assignment::Solve(const float* cost, int n, int* row_to_col) {
  if (n < 1 || n > kMaxSize) throw std::invalid_argument("Assignment: n must be in [1, 32]");
  switch (n) {
    case 1:
      return SolveByEnumeration<1>(cost, row_to_col);
    case 2:
      return SolveByEnumeration<2>(cost, row_to_col);
    case 3:
      return SolveByEnumeration<3>(cost, row_to_col);
    case 4:
      return SolveByEnumeration<4>(cost, row_to_col);
    default:
      break;
  }
  constexpr float kInf = std::numeric_limits<float>::infinity();
  float u[kMaxSize + 1] = {}, v[kMaxSize + 1] = {}, minv[kMaxSize + 1];
  int p[kMaxSize + 1] = {}, way[kMaxSize + 1] = {};
  bool used[kMaxSize + 1];
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    for (int j = 0; j <= n; ++j) {
      minv[j] = kInf;
      used[j] = false;
    }
    do {
      used[j0] = true;
      const int i0 = p[j0];
      const float ui0 = u[i0];
      const float* row = cost + (i0 - 1) * n;
      float delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const float cur = row[j - 1] - ui0 - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  float total = 0.0f;
  for (int j = 1; j <= n; ++j) {
    row_to_col[p[j] - 1] = j - 1;
    total += cost[(p[j] - 1) * n + (j - 1)];
  }
  return total;
}

}  // namespace flotilla::sim
