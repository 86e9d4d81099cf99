#include "policy/blas_threads.h"

#include <dlfcn.h>

namespace flotilla::policy {
namespace {

template <typename Fn>
Fn Lookup(const char* name) {
  return reinterpret_cast<Fn>(dlsym(RTLD_DEFAULT, name));
}

}  // namespace

void SetBlasThreads(int threads) {
  if (auto set = Lookup<void (*)(int)>("openblas_set_num_threads"); set != nullptr) {
    set(threads < 1 ? 1 : threads);
  }
}

int BlasThreads() {
  auto get = Lookup<int (*)()>("openblas_get_num_threads");
  return get != nullptr ? get() : -1;
}

}  // namespace flotilla::policy
