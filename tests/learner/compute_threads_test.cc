#include "learner/compute_threads.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

namespace flotilla::learner {
namespace {

TEST(ComputeThreadsTest, HoldsTorchAndOpenBlasToOneThreadEach) {
  const int blas = ConfigureComputeThreads(1);
  EXPECT_EQ(torch::get_num_threads(), 1);
  // Debian's LibTorch calls the system BLAS; the project depends on OpenBLAS (pthread).
  EXPECT_EQ(blas, 1) << "OpenBLAS not loaded: is libopenblas0-pthread the selected BLAS?";
  EXPECT_EQ(OpenBlasThreads(), 1);
}

TEST(ComputeThreadsTest, TorchMatmulAgreesWithAHandComputedProduct) {
  ConfigureComputeThreads(1);
  torch::manual_seed(3);
  const torch::Tensor a = torch::randn({64, 32});
  const torch::Tensor b = torch::randn({32, 16});
  const torch::Tensor c = torch::matmul(a, b);
  auto A = a.accessor<float, 2>();
  auto B = b.accessor<float, 2>();
  auto C = c.accessor<float, 2>();
  for (int i = 0; i < 64; i += 7) {
    for (int j = 0; j < 16; j += 3) {
      double s = 0;
      for (int k = 0; k < 32; ++k) s += A[i][k] * B[k][j];
      EXPECT_NEAR(C[i][j], s, 1e-4);
    }
  }
}

}  // namespace
}  // namespace flotilla::learner
