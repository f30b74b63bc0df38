// Internal to the SDF builders: the grid layout they share, and slab-parallel loops.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "engine/core/error.h"
#include "engine/scene/aabb.h"
#include "engine/scene/sdf_builder.h"

namespace skytopia::scene::detail {

struct SdfGrid {
  Eigen::Vector3f origin;
  float h;
  Eigen::Vector3i dims;
  size_t count() const { return static_cast<size_t>(dims.x()) * dims.y() * dims.z(); }
  size_t index(int i, int j, int k) const {
    return static_cast<size_t>(i) +
           static_cast<size_t>(dims.x()) * (j + static_cast<size_t>(dims.y()) * k);
  }
  Eigen::Vector3f node(int i, int j, int k) const {
    return origin +
           h * Eigen::Vector3f(static_cast<float>(i), static_cast<float>(j), static_cast<float>(k));
  }
};

/// The padded grid over `region`. `what` names the input in errors.
inline SdfGrid make_sdf_grid(const Aabb& region, const SdfOptions& o, const std::string& what) {
  SKY_DEMAND(o.voxel > 0.f);
  if (region.is_empty() || !region.min.allFinite() || !region.max.allFinite())
    throw core::InputError(what, "scene region is empty or not finite");
  SdfGrid g;
  g.h = o.voxel;
  g.origin = region.min - Eigen::Vector3f::Constant(o.padding);
  const Eigen::Vector3f size = region.size() + Eigen::Vector3f::Constant(2.f * o.padding);
  uint64_t total = 1;
  for (int a = 0; a < 3; ++a) {
    const double n = std::ceil(static_cast<double>(size[a]) / g.h) + 1.0;
    if (n > 1e6) throw core::InputError(what, "scene region is too large for the SDF grid");
    g.dims[a] = std::max(2, static_cast<int>(n));
    total *= static_cast<uint64_t>(g.dims[a]);
  }
  if (total > o.max_voxels)
    throw core::InputError(what, "scene region needs " + std::to_string(total) + " SDF voxels at " +
                                     std::to_string(g.h) + " m; the limit is " +
                                     std::to_string(o.max_voxels));
  return g;
}

/// Calls f(begin, end) on `threads` disjoint ranges of [0, n), so that each thread owns the slab
/// of the grid it writes.
template <typename F>
void parallel_slabs(int n, int threads, F&& f) {
  threads = std::clamp(threads, 1, std::max(1, n / 4));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(f, n * t / threads, n * (t + 1) / threads);
  f(0, n / threads);
  for (auto& th : pool) th.join();
}

}  // namespace skytopia::scene::detail
