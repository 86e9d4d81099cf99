#pragma once

namespace flotilla::learner {

// Holds LibTorch's intra-op and inter-op pools and OpenBLAS's pool to `threads` each.
// OpenBLAS threads and torch threads oversubscribe a small machine (README, "Measured"), so
// each worker thread gets one BLAS thread. It also tells glibc to keep freed memory in the
// process: training frees and reallocates the same tensors every update, and handing them
// back to the kernel costs page faults.
// Returns the OpenBLAS thread count now in force, or -1 if OpenBLAS is not the BLAS loaded.
int ConfigureComputeThreads(int threads);

// The number of OpenBLAS threads in force, or -1 if OpenBLAS is not loaded.
int OpenBlasThreads();

}  // namespace flotilla::learner
