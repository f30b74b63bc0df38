#include "engine/scene/distance_transform.h"

#include <algorithm>
#include <thread>

#include "engine/core/error.h"

namespace skytopia::scene {

void distance_transform_1d(float* f, int n, int stride, EdtScratch* scratch) {
  // Lower envelope of the parabolas y = (q - p)^2 + f[p]. v: parabola apexes, z: envelope breaks.
  scratch->resize(n);
  float* d = scratch->d.data();
  int* v = scratch->v.data();
  float* z = scratch->z.data();
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<float>::infinity();
  z[1] = std::numeric_limits<float>::infinity();
  auto intersect = [&](int q, int p) {
    return ((f[q * stride] + static_cast<float>(q) * q) -
            (f[p * stride] + static_cast<float>(p) * p)) /
           (2.f * static_cast<float>(q - p));
  };
  for (int q = 1; q < n; ++q) {
    float s = intersect(q, v[k]);
    while (s <= z[k]) {  // z[0] is -inf, so this stops at k == 0
      --k;
      s = intersect(q, v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<float>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < static_cast<float>(q)) ++k;
    const float dq = static_cast<float>(q - v[k]);
    d[q] = dq * dq + f[v[k] * stride];
  }
  for (int q = 0; q < n; ++q) f[q * stride] = d[q];
}

namespace {

// Runs the 1D transform along one axis for every line of the grid, spreading lines over threads.
void transform_axis(float* data, const Eigen::Vector3i& dims, int axis, int threads) {
  const int n = dims[axis];
  const int stride = axis == 0 ? 1 : axis == 1 ? dims.x() : dims.x() * dims.y();
  const int a = axis == 0 ? 1 : 0;  // the two other axes, enumerated as (u, w)
  const int b = axis == 2 ? 1 : 2;
  const int nu = dims[a], nw = dims[b];
  const int su = a == 0 ? 1 : dims.x();
  const int sw = b == 1 ? dims.x() : dims.x() * dims.y();
  // Along y and z a line's samples lie a row or a slice apart, so walking one line misses the
  // cache at every sample. Lines next to each other in x are next to each other in memory: copy a
  // block of them into a contiguous buffer, transform, and copy back, a cache line at a time.
  constexpr int kBlock = 16;
  const int group = axis == 0 ? 1 : kBlock;
  const int blocks_u = (nu + group - 1) / group;
  const int lines = blocks_u * nw;
  auto work = [&](int begin, int end) {
    EdtScratch scratch;
    std::vector<float> buffer(static_cast<size_t>(group) * n);
    for (int l = begin; l < end; ++l) {
      const int u0 = (l % blocks_u) * group, w = l / blocks_u;
      float* base = data + static_cast<size_t>(u0) * su + static_cast<size_t>(w) * sw;
      if (axis == 0) {
        distance_transform_1d(base, n, stride, &scratch);
        continue;
      }
      const int width = std::min(group, nu - u0);
      for (int q = 0; q < n; ++q)
        for (int g = 0; g < width; ++g)
          buffer[static_cast<size_t>(g) * n + q] = base[static_cast<size_t>(q) * stride + g];
      for (int g = 0; g < width; ++g)
        distance_transform_1d(buffer.data() + static_cast<size_t>(g) * n, n, 1, &scratch);
      for (int q = 0; q < n; ++q)
        for (int g = 0; g < width; ++g)
          base[static_cast<size_t>(q) * stride + g] = buffer[static_cast<size_t>(g) * n + q];
    }
  };
  threads = std::clamp(threads, 1, std::max(1, lines / 8));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t)
    pool.emplace_back(work, lines * t / threads, lines * (t + 1) / threads);
  work(0, lines / threads);
  for (auto& th : pool) th.join();
}

}  // namespace

void squared_distance_transform(std::vector<float>* f, const Eigen::Vector3i& dims, int threads) {
  SKY_DEMAND(dims.minCoeff() > 0);
  SKY_DEMAND(f->size() == static_cast<size_t>(dims.x()) * dims.y() * dims.z());
  for (int axis = 0; axis < 3; ++axis) transform_axis(f->data(), dims, axis, threads);
}

}  // namespace skytopia::scene
