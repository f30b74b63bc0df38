#include "policy/threads.h"

#include <ATen/Parallel.h>
#include <gtest/gtest.h>

namespace skytopia::policy {
namespace {

// Debian's libtorch runs on OpenBLAS, so set_threads must reach it as well as torch's pool.
TEST(Threads, TorchAndOpenBlasFollowOneCount) {
  for (int n : {1, 2, 1}) {
    set_threads(n);
    EXPECT_EQ(at::get_num_threads(), n);
    EXPECT_EQ(blas_threads(), n);
  }
}

TEST(Threads, FewerThanOneIsOne) {
  set_threads(0);
  EXPECT_EQ(at::get_num_threads(), 1);
  EXPECT_EQ(blas_threads(), 1);
}

}  // namespace
}  // namespace skytopia::policy
