// Where the expert may fly: a 2D grid over the flight-altitude band, built from the scene's SDF.
//
//   nav::OccupancyGrid grid = nav::OccupancyGrid::from_sdf(scene.sdf, spec.bounds,
//                                                          spec.flight_z_min, spec.flight_z_max,
//                                                          nav::kDefaultInflation);
//   if (grid.free_at({x, y})) ...
//   float c = grid.clearance_at({x, y});   // metres to the nearest surface in the band
//
// A cell's clearance is the smallest SDF value over the band's grid nodes above it; the cell is
// free when that clearance is at least the inflation (body radius plus a safety margin) and its
// centre lies inside the scene bounds. This is the same rule as scene::navigable_area, so the
// expert flies exactly the area the scene reports as navigable at that clearance.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/scene/aabb.h"
#include "engine/scene/sdf.h"

namespace skytopia::nav {

/// Body radius (0.1 m) plus a 0.15 m margin.
inline constexpr float kDefaultInflation = 0.25f;

/// The cell (i, j) of an nx × ny grid of `cell` metres, whose cell (0, 0) is centred at `origin`,
/// whose centre is nearest to p. Far-away or non-finite points land on a cell just outside the
/// grid (-1 or n on an axis), never on an overflowed integer.
Eigen::Vector2i nearest_cell(const Eigen::Vector2f& p, const Eigen::Vector2f& origin, float cell,
                             int nx, int ny);

class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  /// Cells sit on the SDF's horizontal nodes (cell size = SDF voxel), clipped to `bounds`.
  static OccupancyGrid from_sdf(const scene::Sdf& sdf, const scene::Aabb& bounds, float z_min,
                                float z_max, float inflation);
  /// A grid from explicit per-cell clearances ([ny][nx], x fastest), for tests.
  OccupancyGrid(Eigen::Vector2f origin, float cell, int nx, int ny, std::vector<float> clearance,
                float inflation);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  float cell() const { return cell_; }
  float inflation() const { return inflation_; }
  /// World xy of cell (0, 0)'s centre.
  const Eigen::Vector2f& origin() const { return origin_; }

  bool inside(int i, int j) const { return i >= 0 && j >= 0 && i < nx_ && j < ny_; }
  size_t index(int i, int j) const { return static_cast<size_t>(j) * nx_ + i; }
  bool free(int i, int j) const { return inside(i, j) && free_[index(i, j)] != 0; }
  float clearance(int i, int j) const { return clearance_[index(i, j)]; }

  /// Centre of cell (i, j), world xy.
  Eigen::Vector2f centre(int i, int j) const {
    return origin_ + cell_ * Eigen::Vector2f(static_cast<float>(i), static_cast<float>(j));
  }
  /// The cell whose centre is nearest to p (may be outside the grid).
  Eigen::Vector2i cell_of(const Eigen::Vector2f& p) const;
  bool free_at(const Eigen::Vector2f& p) const;
  /// Clearance of the cell nearest p; 0 outside the grid.
  float clearance_at(const Eigen::Vector2f& p) const;
  /// True when every cell the segment a-b passes through (supercover) is free.
  bool segment_free(const Eigen::Vector2f& a, const Eigen::Vector2f& b) const;

  size_t free_cells() const;

 private:
  Eigen::Vector2f origin_ = Eigen::Vector2f::Zero();
  float cell_ = 0.1f;
  int nx_ = 0, ny_ = 0;
  float inflation_ = kDefaultInflation;
  std::vector<float> clearance_;
  std::vector<uint8_t> free_;
};

}  // namespace skytopia::nav
