#include "learner/compute_threads.h"

#include <malloc.h>
#include <torch/torch.h>

#include "policy/blas_threads.h"

namespace flotilla::learner {

int OpenBlasThreads() { return policy::BlasThreads(); }

int ConfigureComputeThreads(int threads) {
  // Training allocates and frees the same few-hundred-KiB tensors every update; glibc would
  // hand each back to the kernel (mmap/munmap) and fault its pages in again, which cost a
  // fifth of an update's time. Keep freed memory in the process instead.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  if (threads < 1) threads = 1;
  torch::set_num_threads(threads);
  policy::SetBlasThreads(threads);
  return OpenBlasThreads();
}

}  // namespace flotilla::learner
