#include "learner/small_gemm.h"

#include <cblas.h>

#include <algorithm>

// The sanitizers cannot see into JIT-generated code, so their builds run the BLAS path.
#if !defined(__SANITIZE_THREAD__) && !defined(__SANITIZE_ADDRESS__)
#define FLOTILLA_SMALL_GEMM_JIT 1
#include <libxsmm.h>
#endif

namespace flotilla::learner {

void BlasGemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
              int64_t lda, const float* b, int64_t ldb, float beta, float* c, int64_t ldc) {
  cblas_sgemm(CblasRowMajor, trans_a ? CblasTrans : CblasNoTrans,
              trans_b ? CblasTrans : CblasNoTrans, static_cast<int>(m), static_cast<int>(n),
              static_cast<int>(k), 1.0f, a, static_cast<int>(lda), b, static_cast<int>(ldb), beta,
              c, static_cast<int>(ldc));
}

#ifndef FLOTILLA_SMALL_GEMM_JIT

void SmallGemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
               int64_t lda, const float* b, int64_t ldb, float beta, float* c, int64_t ldc,
               const RowsDone* rows_done) {
  BlasGemm(trans_a, trans_b, m, n, k, a, lda, b, ldb, beta, c, ldc);
  if (rows_done != nullptr) (*rows_done)(0, m);
}

#else

namespace {

// libxsmm's own default bound on each dimension of a kernel (LIBXSMM_CONFIG_MAX_M, _N, _K).
constexpr int64_t kTile = 64;

// A column-major libxsmm kernel C' [m'][n'] = A' [m'][k'] . B' [k'][n'] (+ C' when accumulate),
// B' transposed when trans_b; nullptr when libxsmm has none for the shape.
libxsmm_smmfunction Kernel(int64_t m, int64_t n, int64_t k, int64_t lda, int64_t ldb, int64_t ldc,
                           bool accumulate, bool trans_b) {
  const float alpha = 1.0f, beta = accumulate ? 1.0f : 0.0f;
  const int flags =
      (accumulate ? 0 : LIBXSMM_GEMM_FLAG_BETA_0) | (trans_b ? LIBXSMM_GEMM_FLAG_TRANS_B : 0);
  const libxsmm_blasint la = lda, lb = ldb, lc = ldc;
  return libxsmm_smmdispatch(static_cast<libxsmm_blasint>(m), static_cast<libxsmm_blasint>(n),
                             static_cast<libxsmm_blasint>(k), &la, &lb, &lc, &alpha, &beta, &flags,
                             nullptr);
}

}  // namespace

// A row-major buffer read column-major is its transpose, so row-major C = op(A) op(B) is
// column-major C^T = op(B)^T op(A)^T on the same buffers: libxsmm's A is our B, its B our A,
// m' = n, n' = m.
void SmallGemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
               int64_t lda, const float* b, int64_t ldb, float beta, float* c, int64_t ldc,
               const RowsDone* rows_done) {
  const bool accumulate = beta != 0.0f;
  if (m <= 0 || n <= 0) return;
  // libxsmm 1.17 has no kernel with its A (our B) transposed.
  const bool fits = n <= kTile && k > 0 && (!accumulate || beta == 1.0f) && !trans_b;
  if (!fits) {
    BlasGemm(trans_a, trans_b, m, n, k, a, lda, b, ldb, beta, c, ldc);
    if (rows_done != nullptr) (*rows_done)(0, m);
    return;
  }
  if (!trans_a) {
    // The rows of C in tiles of 64, each one kernel call over the whole inner dimension.
    const int64_t rows = std::min(m, kTile);
    const libxsmm_smmfunction tile = Kernel(n, rows, k, ldb, lda, ldc, accumulate, false);
    const libxsmm_smmfunction rest =
        m % rows == 0 ? tile : Kernel(n, m % rows, k, ldb, lda, ldc, accumulate, false);
    if (tile == nullptr || rest == nullptr) {
      BlasGemm(trans_a, trans_b, m, n, k, a, lda, b, ldb, beta, c, ldc);
      if (rows_done != nullptr) (*rows_done)(0, m);
      return;
    }
    for (int64_t r = 0; r < m; r += rows) {
      const int64_t block = std::min(rows, m - r);
      (block == rows ? tile : rest)(b, a + r * lda, c + r * ldc);
      if (rows_done != nullptr) (*rows_done)(r, block);
    }
    return;
  }
  // trans_a: a weight gradient, whose inner dimension is the batch's rows. C (a layer's
  // weights) in blocks of 64 rows, each taking the inner dimension in chunks of 64: the first
  // chunk sets the block when beta is 0, the others (the last one shorter) add to it.
  for (int64_t i = 0; i < m; i += kTile) {
    const int64_t block = std::min(kTile, m - i);
    const int64_t first = std::min(kTile, k), tail = k > kTile ? (k - first) % kTile : 0;
    const libxsmm_smmfunction start = Kernel(n, block, first, ldb, lda, ldc, accumulate, true);
    const libxsmm_smmfunction next =
        k - first >= kTile ? Kernel(n, block, kTile, ldb, lda, ldc, true, true) : start;
    const libxsmm_smmfunction last =
        tail > 0 ? Kernel(n, block, tail, ldb, lda, ldc, true, true) : start;
    if (start == nullptr || next == nullptr || last == nullptr) {
      BlasGemm(true, false, block, n, k, a + i, lda, b, ldb, beta, c + i * ldc, ldc);
      continue;
    }
    start(b, a + i, c + i * ldc);
    int64_t r = first;
    for (; r + kTile <= k; r += kTile) next(b + r * ldb, a + r * lda + i, c + i * ldc);
    if (r < k) last(b + r * ldb, a + r * lda + i, c + i * ldc);
  }
  if (rows_done != nullptr) (*rows_done)(0, m);
}

#endif

}  // namespace flotilla::learner
