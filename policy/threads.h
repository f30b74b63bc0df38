// The CPU threads of torch's intra-op pool and of the BLAS library under it, set together.
//
//   policy::set_threads(1);   // torch on one thread, and OpenBLAS too
//
// Torch's pool does not bound OpenBLAS, which starts a thread per core of its own. On a 2-core
// machine a deployed query at one torch thread took 26 ms with OpenBLAS on two threads and 19 ms
// with both on one. Plain C++: the command line includes it without torch's headers.
#pragma once

namespace skytopia::policy {

/// Sets torch's intra-op threads and, when the process has OpenBLAS, its threads to `threads`
/// (at least 1).
void set_threads(int threads);

/// OpenBLAS's thread count, or 0 when the process has no OpenBLAS.
int blas_threads();

}  // namespace skytopia::policy
