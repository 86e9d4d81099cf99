#include "sim/assignment.h"

#include <limits>
#include <stdexcept>

namespace flotilla::sim {

// Rows are added one at a time; each is connected by a shortest augmenting path over
// reduced costs (columns indexed from 1, column 0 is the virtual start).
float Assignment::Solve(const float* cost, int n, int* row_to_col) {
  if (n < 1 || n > kMaxSize) throw std::invalid_argument("Assignment: n must be in [1, 32]");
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
