// Builds signed distance fields: from a triangle mesh (the usual case), or from a capture's
// Gaussians when it comes without a mesh.
//
//   scene::Sdf sdf = scene::sdf_from_mesh(mesh, spec.bounds);             // 10 cm voxels by
//   default scene::Sdf sdf2 = scene::sdf_from_gaussians(world_cloud, spec.bounds);  // occupancy,
//   then SDF
//
// Mesh: exact point-triangle distances in a narrow band around the surface seed an exact Euclidean
// distance transform for the rest of the grid. The sign comes from the winding number along
// vertical rays, counted from the top of the grid down, so unions of closed solids come out right
// where they overlap, and a single-sided ground surface is solid below and free above. Gaussians:
// the opacity-weighted density on the grid is thresholded to occupancy; the field is the distance
// to the occupancy boundary, negative inside.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "engine/scene/aabb.h"
#include "engine/scene/collision_mesh.h"
#include "engine/scene/gaussian_cloud.h"
#include "engine/scene/sdf.h"

namespace skytopia::scene {

struct SdfOptions {
  float voxel = 0.1f;    ///< grid spacing, metres
  float padding = 0.3f;  ///< margin added around the region on every side, metres
  int threads = 2;
  /// Grids larger than this are refused with core::InputError: the region is too large for the
  /// voxel size (a km-wide capture at 10 cm would need tens of gigabytes).
  uint64_t max_voxels = 300'000'000;
};

/// Headroom of the SDF above the flight band. The drone holds its altitude inside the band, so the
/// field is only stored up to here; above it Sdf::value() still grows with the distance.
inline constexpr float kSdfHeadroom = 2.f;

/// The part of a scene's bounds that its SDF covers: all of it up to flight_z_max + kSdfHeadroom.
inline Aabb sdf_region(const Aabb& bounds, float flight_z_max) {
  Aabb r = bounds;
  r.max.z() = std::max(r.min.z() + 0.5f, std::min(r.max.z(), flight_z_max + kSdfHeadroom));
  return r;
}

Sdf sdf_from_mesh(const CollisionMesh& mesh, const Aabb& region, const SdfOptions& options = {});

/// `cloud` must already be in the world frame. Nodes where the summed opacity-weighted density
/// o * exp(-d^T Sigma^-1 d / 2) reaches `density_threshold` are occupied. Scales below half a voxel
/// are widened to half a voxel so that thin surfaces still register on the grid.
Sdf sdf_from_gaussians(const GaussianCloud& cloud, const Aabb& region,
                       const SdfOptions& options = {}, float density_threshold = 0.5f);

/// Occupancy grid (1 = solid, x fastest) to signed distance: distance to the nearest node of the
/// other kind, less half a voxel, negative inside.
Sdf sdf_from_occupancy(const std::vector<uint8_t>& occupied, const Eigen::Vector3f& origin,
                       float voxel, const Eigen::Vector3i& dims, int threads);

}  // namespace skytopia::scene
