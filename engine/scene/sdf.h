// A signed distance field on a regular grid: negative inside solid material, positive in free
// space.
//
//   scene::Sdf sdf = scene::sdf_from_mesh(mesh, scene_bounds);   // sdf_builder.h, 10 cm voxels
//   float clearance = sdf.value(drone_position);                 // metres, trilinear
//   Eigen::Vector3f away = sdf.gradient(drone_position);         // points away from the nearest
//   surface sdf.save("scene/sdf.bin");  auto again = scene::Sdf::load("scene/sdf.bin");
//
// Samples sit on grid nodes origin + voxel * (i, j, k), x fastest. Outside the grid the value is
// the value at the nearest node of the grid's box plus the distance to that box, which never
// underestimates the clearance that the grid itself reports at its border.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/scene/aabb.h"

namespace skytopia::scene {

class Sdf {
 public:
  Sdf() = default;
  /// `values` has dims.x() * dims.y() * dims.z() entries, x fastest.
  Sdf(Eigen::Vector3f origin, float voxel, Eigen::Vector3i dims, std::vector<float> values);

  bool empty() const { return values_.empty(); }
  const Eigen::Vector3f& origin() const { return origin_; }
  float voxel() const { return voxel_; }
  const Eigen::Vector3i& dims() const { return dims_; }
  /// The box spanned by the grid nodes.
  Aabb box() const;
  size_t index(int i, int j, int k) const {
    return static_cast<size_t>(i) +
           static_cast<size_t>(dims_.x()) * (j + static_cast<size_t>(dims_.y()) * k);
  }
  float at(int i, int j, int k) const { return values_[index(i, j, k)]; }
  Eigen::Vector3f node(int i, int j, int k) const {
    return origin_ + voxel_ * Eigen::Vector3f(static_cast<float>(i), static_cast<float>(j),
                                              static_cast<float>(k));
  }
  const std::vector<float>& values() const { return values_; }

  /// Trilinear signed distance at p, metres.
  float value(const Eigen::Vector3f& p) const;
  /// Gradient of the trilinear interpolant at p (not normalised; about unit length away from
  /// the medial axis).
  Eigen::Vector3f gradient(const Eigen::Vector3f& p) const;
  /// Both at once, sharing the cell lookup.
  float value_and_gradient(const Eigen::Vector3f& p, Eigen::Vector3f* gradient) const;

  /// Binary cache file: magic, dims, origin, voxel, values. Written to a temporary file and
  /// renamed, so an interrupted save never leaves a half-written cache.
  void save(const std::string& path) const;
  /// Throws core::InputError naming `path` when the file is not a complete, finite SDF.
  static Sdf load(const std::string& path);

 private:
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  float voxel_ = 0.1f;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<float> values_;
};

}  // namespace skytopia::scene

namespace skytopia::scene {

/// The clearance of the flight band seen from above: for every grid column whose node lies inside
/// `bounds` horizontally, the smallest SDF value over its nodes with z in [z_min, z_max].
struct BandClearance {
  int i0 = 0, j0 = 0;  ///< SDF node indices of column (0, 0)
  int nx = 0, ny = 0;
  Eigen::Vector2f origin = Eigen::Vector2f::Zero();  ///< world xy of column (0, 0)
  float cell = 0.1f;                                 ///< the SDF voxel
  bool band_has_nodes = false;   ///< false when no node lies in [z_min, z_max]: all values 0
  std::vector<float> clearance;  ///< [ny][nx], x fastest, metres
  float at(int i, int j) const { return clearance[static_cast<size_t>(j) * nx + i]; }
};
BandClearance band_clearance(const Sdf& sdf, const Aabb& bounds, float z_min, float z_max);

/// Area (m^2) of the columns of band_clearance() with at least `clearance` of free space: the
/// navigable area of the flight band (0 when the band holds no node).
double navigable_area(const Sdf& sdf, const Aabb& bounds, float z_min, float z_max,
                      float clearance);

}  // namespace skytopia::scene
