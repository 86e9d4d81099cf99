#include "learner/compute_threads.h"

#include <dlfcn.h>
#include <malloc.h>
#include <torch/torch.h>

namespace flotilla::learner {
namespace {

// Debian selects the BLAS through alternatives, so OpenBLAS is looked up at run time.
template <typename Fn>
Fn Lookup(const char* name) {
  return reinterpret_cast<Fn>(dlsym(RTLD_DEFAULT, name));
}

}  // namespace

int OpenBlasThreads() {
  auto get = Lookup<int (*)()>("openblas_get_num_threads");
  return get != nullptr ? get() : -1;
}

int ConfigureComputeThreads(int threads) {
  // Training allocates and frees the same few-hundred-KiB tensors every update; glibc would
  // hand each back to the kernel (mmap/munmap) and fault its pages in again, which cost a
  // fifth of an update's time. Keep freed memory in the process instead.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  if (threads < 1) threads = 1;
  torch::set_num_threads(threads);
  if (auto set = Lookup<void (*)(int)>("openblas_set_num_threads"); set != nullptr) set(threads);
  return OpenBlasThreads();
}

}  // namespace flotilla::learner
