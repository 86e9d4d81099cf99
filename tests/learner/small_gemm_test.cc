#include "learner/small_gemm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace flotilla::learner {
namespace {

struct Shape {
  bool trans_a, trans_b;
  int64_t m, n, k;
  float beta;
  int64_t pad;  // added to every leading dimension
};

// SmallGemm against cblas_sgemm on one shape, C starting from the same values (for beta 0
// they are large, so that a kernel adding onto C instead of setting it shows).
void ExpectSameAsBlas(const Shape& s, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const int64_t lda = (s.trans_a ? s.m : s.k) + s.pad, ldb = (s.trans_b ? s.k : s.n) + s.pad,
                ldc = s.n + s.pad;
  std::vector<float> a(static_cast<size_t>((s.trans_a ? s.k : s.m) * lda)),
      b(static_cast<size_t>((s.trans_b ? s.n : s.k) * ldb)), c(static_cast<size_t>(s.m * ldc));
  for (float& v : a) v = u(rng);
  for (float& v : b) v = u(rng);
  for (float& v : c) v = s.beta == 0.0f ? 1e6f : u(rng);
  std::vector<float> want = c;
  BlasGemm(s.trans_a, s.trans_b, s.m, s.n, s.k, a.data(), lda, b.data(), ldb, s.beta, want.data(),
           ldc);
  SmallGemm(s.trans_a, s.trans_b, s.m, s.n, s.k, a.data(), lda, b.data(), ldb, s.beta, c.data(),
            ldc);
  // Sums of k products of numbers in [-1, 1], added in another order.
  const float tol = 1e-5f * static_cast<float>(s.k + 1);
  for (int64_t i = 0; i < s.m; ++i) {
    for (int64_t j = 0; j < s.n; ++j) {
      ASSERT_NEAR(c[static_cast<size_t>(i * ldc + j)], want[static_cast<size_t>(i * ldc + j)], tol)
          << "trans_a " << s.trans_a << " trans_b " << s.trans_b << " m " << s.m << " n " << s.n
          << " k " << s.k << " beta " << s.beta << " pad " << s.pad << " at " << i << "," << j;
    }
  }
  // Padding between rows is never written.
  for (int64_t i = 0; i < s.m; ++i) {
    for (int64_t j = s.n; j < ldc; ++j) {
      ASSERT_EQ(c[static_cast<size_t>(i * ldc + j)], want[static_cast<size_t>(i * ldc + j)]);
    }
  }
}

// The products of an MLP pass at batch 1024 over 2 workers (512 rows): forward, the
// gradient of a layer's input (by the transposed weights) and of its weights (A transposed,
// the rows inner), with output layers 1 and 2 wide and row counts not a multiple of 64.
TEST(SmallGemmTest, TheMlpPassShapesMatchBlas) {
  std::mt19937 rng(7);
  for (const int64_t rows : {512, 100, 7}) {
    for (const int64_t out : {64, 2, 1}) {
      for (const int64_t in : {64, 60, 18}) {
        for (const float beta : {0.0f, 1.0f}) {
          ExpectSameAsBlas({false, false, rows, out, in, beta, 0}, rng);
          ExpectSameAsBlas({false, false, rows, in, out, beta, 0}, rng);
          ExpectSameAsBlas({true, false, in, out, rows, beta, 0}, rng);
        }
      }
    }
  }
}

// Any shape: those no kernel takes (wider than 64, both transposed) reach BLAS and still
// give its result.
TEST(SmallGemmTest, RandomShapesAndLeadingDimensionsMatchBlas) {
  std::mt19937 rng(11);
  for (int t = 0; t < 300; ++t) {
    const Shape s{(t & 1) != 0,
                  (t & 2) != 0,
                  1 + static_cast<int64_t>(rng() % 140),
                  1 + static_cast<int64_t>(rng() % 100),
                  1 + static_cast<int64_t>(rng() % 600),
                  (t & 4) != 0 ? 1.0f : 0.0f,
                  static_cast<int64_t>(rng() % 3)};
    ExpectSameAsBlas(s, rng);
  }
}

// rows_done sees every row of C exactly once, in order, each block already final.
TEST(SmallGemmTest, RowsDoneSeesEachFinalBlockOnce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (const int64_t m : {512, 130, 64, 5}) {
    const int64_t n = 64, k = 64;
    std::vector<float> a(static_cast<size_t>(m * k)), b(static_cast<size_t>(k * n)),
        c(static_cast<size_t>(m * n)), want(static_cast<size_t>(m * n));
    for (float& v : a) v = u(rng);
    for (float& v : b) v = u(rng);
    BlasGemm(false, false, m, n, k, a.data(), k, b.data(), n, 0.0f, want.data(), n);
    int64_t next = 0;
    auto check = [&](int64_t r0, int64_t rows) {
      ASSERT_EQ(r0, next);
      ASSERT_GT(rows, 0);
      for (int64_t i = r0 * n; i < (r0 + rows) * n; ++i) {
        ASSERT_NEAR(c[static_cast<size_t>(i)], want[static_cast<size_t>(i)], 1e-3f);
      }
      next = r0 + rows;
    };
    const RowsDone done(check);
    SmallGemm(false, false, m, n, k, a.data(), k, b.data(), n, 0.0f, c.data(), n, &done);
    EXPECT_EQ(next, m);
  }
}

}  // namespace
}  // namespace flotilla::learner
