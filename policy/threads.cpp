#include "policy/threads.h"

#include <ATen/Parallel.h>
#include <dlfcn.h>

#include <algorithm>

namespace skytopia::policy {
namespace {

// OpenBLAS's entry points, looked up in the process: libtorch may sit on another BLAS.
template <typename F>
F openblas(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_DEFAULT, name));
}

}  // namespace

void set_threads(int threads) {
  threads = std::max(1, threads);
  at::set_num_threads(threads);
  if (auto set = openblas<void (*)(int)>("openblas_set_num_threads")) set(threads);
}

int blas_threads() {
  auto get = openblas<int (*)()>("openblas_get_num_threads");
  return get ? get() : 0;
}

}  // namespace skytopia::policy
