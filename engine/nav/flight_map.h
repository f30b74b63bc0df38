// What a drone has seen of its flight band: a 2D grid of occupancy scores in a fixed frame, filled
// from the obstacle points of its views (nav::obstacle_points) at poses it knows.
//
//   nav::FlightMap map(centre, /*half_extent=*/30.f);            // 0.2 m cells
//   map.add_view(points, position, yaw, half_fov);                // hits, and misses before them
//   nav::OccupancyGrid grid = map.grid(/*inflation=*/0.3f);       // what is unseen counts as free
//   std::optional<nav::Path> path = nav::plan_path(grid, position, goal);
//
// Each view scores its points' cells up by `hit`. Along each of `bearings` rays across the field of
// view, the cells before the nearest point that the ray passes within a cell of (at most
// `carve_range` away) score down by `miss`. A cell is occupied while its score is above zero, so a
// surface must be seen more often than seen through: a learned depth's stray points fade as the
// drone looks again.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/nav/occupancy_grid.h"

namespace skytopia::nav {

struct FlightMapOptions {
  float cell = 0.2f;   ///< m
  int hit = 3;         ///< score a view adds to a cell with points in it
  int miss = 1;        ///< score a view takes from a cell its rays pass through
  int max_score = 12;  ///< scores stay in [min_score, max_score]
  int min_score = -6;
  float carve_range = 3.f;  ///< m: rays clear cells no farther than this
  int bearings = 48;        ///< rays a view carves, evenly across its field of view
};

class FlightMap {
 public:
  /// A square map of side 2 · half_extent around `centre`, every cell unseen (score 0).
  FlightMap(const Eigen::Vector2f& centre, float half_extent, FlightMapOptions options = {});

  /// One view's `points` (x forward, y left of a body at `position` turned by `yaw`, as
  /// nav::obstacle_points gives them) seen over a field of view of ±half_fov.
  void add_view(const std::vector<Eigen::Vector2f>& points, const Eigen::Vector2f& position,
                float yaw, float half_fov);
  /// Marks the cells within `radius` of p as known free (the lowest score): where the drone is,
  /// or a goal known to lie in free space.
  void clear(const Eigen::Vector2f& p, float radius);
  /// Every cell unseen again.
  void forget();

  int nx() const { return n_; }
  int ny() const { return n_; }
  float cell() const { return options_.cell; }
  /// Map xy of cell (0, 0)'s centre.
  const Eigen::Vector2f& origin() const { return origin_; }
  /// The cell whose centre is nearest to p (may be outside the map).
  Eigen::Vector2i cell_of(const Eigen::Vector2f& p) const;
  bool inside(int i, int j) const { return i >= 0 && j >= 0 && i < n_ && j < n_; }
  int score(int i, int j) const { return score_[static_cast<size_t>(j) * n_ + i]; }
  bool occupied(int i, int j) const { return inside(i, j) && score(i, j) > 0; }
  size_t occupied_cells() const;

  /// Each cell's distance to the nearest occupied cell's edge ([ny][nx], metres).
  std::vector<float> clearance() const;
  /// The map as a planning grid on that clearance, so unseen cells are free and the search is
  /// optimistic about them. The second form takes clearance() computed once for several margins.
  OccupancyGrid grid(float inflation) const;
  OccupancyGrid grid(std::vector<float> clearance, float inflation) const;

 private:
  void add(const Eigen::Vector2i& c, int delta);

  FlightMapOptions options_;
  Eigen::Vector2f origin_;
  int n_ = 0;
  std::vector<int8_t> score_;  ///< [ny][nx]
};

}  // namespace skytopia::nav
