// Where the drone can fly: a 2D raster of the flight band's free space.
//
//   procedural::NavigableRaster r = procedural::navigable_raster(mesh, bounds, 0.8f, 2.0f);
//   double area = r.area_m2();
//   if (r.free_at({x, y})) spawn_at(x, y, 1.2f);
//
// A cell is free when its centre lies inside the bounds and more than `inflation` from the
// footprint of every solid that reaches into the band [z_min, z_max]. A footprint is the convex
// hull of the solid's vertices seen from above, which is exact for boxes and prisms and errs on the
// safe side for leaning trunks and lumpy blobs. Solids are recovered from the mesh (label_solids),
// so the figure depends on nothing but the mesh, the bounds and the band.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/scene/aabb.h"
#include "engine/scene/collision_mesh.h"

namespace skytopia::scene::procedural {

struct NavigableRaster {
  Eigen::Vector2f origin{0.f, 0.f};  ///< corner of cell (0, 0): bounds.min in x, y
  float cell = 0.1f;                 ///< cell edge, metres
  int nx = 0, ny = 0;
  std::vector<uint8_t> free;  ///< [ny][nx], x fastest; 1 = free

  size_t free_cells() const;
  double area_m2() const { return static_cast<double>(free_cells()) * cell * cell; }
  /// Whether the cell holding `p` is free; false outside the raster.
  bool free_at(const Eigen::Vector2f& p) const;
  /// Centre of cell (i, j).
  Eigen::Vector2f centre(int i, int j) const {
    return origin +
           cell * Eigen::Vector2f(static_cast<float>(i) + 0.5f, static_cast<float>(j) + 0.5f);
  }
};

NavigableRaster navigable_raster(const CollisionMesh& mesh, const Aabb& bounds, float z_min,
                                 float z_max, float inflation = 0.1f, float cell = 0.1f);

}  // namespace skytopia::scene::procedural
