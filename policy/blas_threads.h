#pragma once

namespace flotilla::policy {

// OpenBLAS's thread pool, for every process that multiplies matrices (actor and evaluator
// through PolicyRuntime, learner through its passes). Debian selects the BLAS through
// alternatives, so OpenBLAS's functions are looked up at run time; with another BLAS these
// do nothing.
// Sets OpenBLAS's threads to `threads` (>= 1).
void SetBlasThreads(int threads);
// The number of OpenBLAS threads in force, or -1 if OpenBLAS is not the BLAS loaded.
int BlasThreads();

}  // namespace flotilla::policy
