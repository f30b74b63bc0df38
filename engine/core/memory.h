// Large buffers that fill fast.
//
//   std::vector<float> grid;
//   core::reserve_huge_pages(&grid, nx * ny * nz);  // then assign/resize/push_back as usual
//   grid.assign(nx * ny * nz, 0.f);
//
// First-touch page faults dominate filling a fresh buffer of tens of megabytes: on the VMs this
// project runs on, 100 MB took 270 ms to fill with 4 KiB pages and about 15 ms with transparent
// huge pages. The hint is Linux-only and harmless where it does nothing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace skytopia::core {

/// Asks the OS to back [data, data + bytes) with huge pages. Small ranges are not worth the call.
inline void advise_huge_pages(void* data, size_t bytes) {
#ifdef __linux__
  constexpr uintptr_t kPage = 4096;
  if (bytes < (uintptr_t{8} << 20)) return;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kPage - 1) & ~(kPage - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kPage - 1);
  madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

/// Reserves room for `n` elements in an empty `v`, with the huge-page hint when it is large.
template <typename T>
void reserve_huge_pages(std::vector<T>* v, size_t n) {
  v->reserve(n);
  advise_huge_pages(v->data(), n * sizeof(T));
}

}  // namespace skytopia::core
