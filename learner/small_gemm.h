#pragma once

#include <cstdint>

namespace flotilla::learner {

// A borrowed callable (r0, rows) -> void: the caller keeps it alive for the call it is passed to.
class RowsDone {
 public:
  template <class F>
  explicit RowsDone(F& f)
      : object_(&f),
        call_([](void* o, int64_t r0, int64_t rows) { (*static_cast<F*>(o))(r0, rows); }) {}
  void operator()(int64_t r0, int64_t rows) const { call_(object_, r0, rows); }

 private:
  void* object_;
  void (*call_)(void*, int64_t, int64_t);
};

// C [m][n] = op(A) [m][k] . op(B) [k][n] + beta C, all row-major: the matrix products of the
// hand-written MLP pass. With B not transposed, beta 0 or 1 and an output at most 64 wide (the
// learner's layers) they run as libxsmm JIT kernels on tiles of 64 rows, which read the operands
// where they lie and write C without zeroing it first; OpenBLAS packs both operands and clears C on
// every call, about an eighth of an update at these widths. Every other product, and the sanitizer
// builds, go to cblas_sgemm. Thread-safe.
//
// `rows_done`, when given, is called with each block [r0, r0 + rows) of C's rows as soon as
// they are final: 64 rows at a time on the kernels' path without trans_a, else all at once
// after the product. An activation or its gradient then runs on rows still in the L1 cache.
void SmallGemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
               int64_t lda, const float* b, int64_t ldb, float beta, float* c, int64_t ldc,
               const RowsDone* rows_done = nullptr);

// The same product through cblas_sgemm only: the reference SmallGemm is tested and measured
// against.
void BlasGemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a,
              int64_t lda, const float* b, int64_t ldb, float beta, float* c, int64_t ldc);

}  // namespace flotilla::learner
