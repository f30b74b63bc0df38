// Exact Euclidean distance transform on a 3D voxel grid (Felzenszwalb & Huttenlocher 2012): for
// every voxel, the squared distance, in voxels, to the nearest seed voxel. Linear time, separable
// by axis.
//
//   std::vector<float> f(nx * ny * nz, scene::kEdtFar);
//   f[seed_index] = 0.f;
//   scene::squared_distance_transform(&f, {nx, ny, nz}, /*threads=*/2);  // f now holds d^2 in
//   voxels^2
//
// Index layout is x fastest: i + nx * (j + ny * k).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <vector>

namespace skytopia::scene {

/// The value for "no seed here". Large but finite, so the parabola arithmetic stays finite.
inline constexpr float kEdtFar = 1e20f;

/// Working memory for distance_transform_1d, reused across lines.
struct EdtScratch {
  std::vector<float> d, z;
  std::vector<int> v;
  void resize(int n) {
    d.resize(n);
    z.resize(n + 1);
    v.resize(n);
  }
};

/// One-dimensional transform of n samples read with `stride` from `f`: f[q] <- min_p (q-p)^2 +
/// f[p]. This is the building block of the 3D transform; it is exposed for tests.
void distance_transform_1d(float* f, int n, int stride, EdtScratch* scratch);

/// In-place 3D transform: on input 0 at seeds and kEdtFar elsewhere (or any non-negative initial
/// costs), on output the squared distance in voxel units. Splits rows over `threads` threads.
void squared_distance_transform(std::vector<float>* f, const Eigen::Vector3i& dims, int threads);

}  // namespace skytopia::scene
