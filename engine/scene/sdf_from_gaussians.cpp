// sdf_from_gaussians and sdf_from_occupancy: for captures that come without a collision mesh.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "engine/core/memory.h"
#include "engine/scene/distance_transform.h"
#include "engine/scene/sdf_builder.h"
#include "engine/scene/sdf_grid.h"

namespace skytopia::scene {

namespace {

// Beyond this a Gaussian adds less than 1% of its opacity; 3 sigma, as the renderer cuts it.
constexpr float kExtentSigmas = 3.f;
// Very large Gaussians in real captures are sky and background haze, not obstacles.
constexpr float kMaxExtent = 2.f;

}  // namespace

Sdf sdf_from_occupancy(const std::vector<uint8_t>& occupied, const Eigen::Vector3f& origin,
                       float voxel, const Eigen::Vector3i& dims, int threads) {
  const size_t n = occupied.size();
  SKY_DEMAND(n == static_cast<size_t>(dims.x()) * dims.y() * dims.z());
  std::vector<float> to_solid(n), to_free(n);
  for (size_t i = 0; i < n; ++i) {
    to_solid[i] = occupied[i] ? 0.f : kEdtFar;
    to_free[i] = occupied[i] ? kEdtFar : 0.f;
  }
  squared_distance_transform(&to_solid, dims, threads);
  squared_distance_transform(&to_free, dims, threads);
  std::vector<float> values(n);
  const float half = 0.5f * voxel;
  for (size_t i = 0; i < n; ++i) {
    values[i] = occupied[i] ? -(std::sqrt(to_free[i]) * voxel - half)
                            : std::sqrt(to_solid[i]) * voxel - half;
  }
  return Sdf(origin, voxel, dims, std::move(values));
}

Sdf sdf_from_gaussians(const GaussianCloud& cloud, const Aabb& region, const SdfOptions& options,
                       float density_threshold) {
  SKY_DEMAND(cloud.consistent());
  const detail::SdfGrid g = detail::make_sdf_grid(region, options, "gaussians");
  const Eigen::Vector3f& origin = g.origin;
  const Eigen::Vector3i& dims = g.dims;
  const float h = g.h;
  std::vector<float> density;
  core::reserve_huge_pages(&density, g.count());
  density.assign(g.count(), 0.f);

  // Each thread owns a slab of y so that no two threads add to the same node.
  auto splat = [&](int slab0, int slab1) {
    for (size_t gi = 0; gi < cloud.size(); ++gi) {
      const float o = cloud.opacities[gi];
      if (o < 1.f / 255.f) continue;
      const Eigen::Vector4f& q = cloud.rotations[gi];
      const Eigen::Matrix3f r =
          Eigen::Quaternionf(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
      const Eigen::Vector3f s = cloud.scales[gi].cwiseMax(0.5f * h);
      const Eigen::Matrix3f cov = r * s.cwiseAbs2().asDiagonal() * r.transpose();
      const Eigen::Matrix3f a = r * s.cwiseInverse().cwiseAbs2().asDiagonal() * r.transpose();
      const Eigen::Vector3f& mu = cloud.positions[gi];
      // Box of the 3-sigma ellipsoid: its half-width along an axis is 3 * sqrt(Sigma_aa).
      const Eigen::Vector3f reach = (kExtentSigmas * cov.diagonal().cwiseSqrt())
                                        .cwiseMin(Eigen::Vector3f::Constant(kMaxExtent));
      const Eigen::Vector3f lo = (mu - reach - origin) / h;
      const Eigen::Vector3f hi = (mu + reach - origin) / h;
      const int i0 = std::max(0, static_cast<int>(std::ceil(lo.x())));
      const int j0 = std::max(slab0, static_cast<int>(std::ceil(lo.y())));
      const int i1 = std::min(dims.x() - 1, static_cast<int>(std::floor(hi.x())));
      const int j1 = std::min(slab1 - 1, static_cast<int>(std::floor(hi.y())));
      const int kb = std::max(0, static_cast<int>(std::ceil(lo.z())));
      const int ke = std::min(dims.z() - 1, static_cast<int>(std::floor(hi.z())));
      if (kb > ke || j0 > j1) continue;
      // Per column, d^T A d <= 9 is a quadratic in dz: a_zz dz^2 + 2 b dz + c <= 9. Visit only its
      // roots' interval, so a flat or slanted Gaussian costs its volume, not its bounding box.
      constexpr float kCut = kExtentSigmas * kExtentSigmas;
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          const float dx = origin.x() + h * static_cast<float>(i) - mu.x();
          const float dy = origin.y() + h * static_cast<float>(j) - mu.y();
          const float b = a(0, 2) * dx + a(1, 2) * dy;
          const float c = a(0, 0) * dx * dx + 2.f * a(0, 1) * dx * dy + a(1, 1) * dy * dy;
          const float disc = b * b - a(2, 2) * (c - kCut);
          if (disc < 0.f) continue;
          const float root = std::sqrt(disc);
          const float z_lo = mu.z() + (-b - root) / a(2, 2), z_hi = mu.z() + (-b + root) / a(2, 2);
          const int k_lo = std::max(kb, static_cast<int>(std::ceil((z_lo - origin.z()) / h)));
          const int k_hi = std::min(ke, static_cast<int>(std::floor((z_hi - origin.z()) / h)));
          for (int k = k_lo; k <= k_hi; ++k) {
            const float dz = origin.z() + h * static_cast<float>(k) - mu.z();
            const float power = -0.5f * (c + 2.f * b * dz + a(2, 2) * dz * dz);
            density[g.index(i, j, k)] += o * std::exp(power);
          }
        }
    }
  };
  detail::parallel_slabs(dims.y(), options.threads, splat);

  std::vector<uint8_t> occupied(density.size());
  for (size_t i = 0; i < density.size(); ++i) occupied[i] = density[i] >= density_threshold ? 1 : 0;
  return sdf_from_occupancy(occupied, origin, h, dims, options.threads);
}

}  // namespace skytopia::scene
