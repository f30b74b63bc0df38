// Shortest paths on an OccupancyGrid: A* (8-connected, octile heuristic), Dijkstra as its
// reference, and string-pulling smoothing. The smoothed path's length is the geodesic distance.
//
//   std::optional<nav::Path> p = nav::plan_path(grid, start_xy, goal_xy);
//   if (p) float geodesic = p->length;
//   nav::DistanceField d = nav::distance_field(grid, start_cell);  // every reachable cell at once
//   std::vector<int32_t> region = nav::connected_regions(grid);    // reachability, for the browser
//   std::optional<Eigen::Vector2f> out = nav::nearest_free(grid, p, 1.f);  // out of the margin
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "engine/nav/occupancy_grid.h"

namespace skytopia::nav {

/// Cells from start to goal (both included), or nullopt when the goal is unreachable or either
/// end is blocked. Moves are 8-connected; a diagonal move needs both side cells free (no corner
/// cutting). Step cost is the centre distance (cell or cell·√2).
std::optional<std::vector<Eigen::Vector2i>> astar(const OccupancyGrid& grid,
                                                  const Eigen::Vector2i& start,
                                                  const Eigen::Vector2i& goal);
/// The same search without a heuristic: the reference A* is tested against.
std::optional<std::vector<Eigen::Vector2i>> dijkstra(const OccupancyGrid& grid,
                                                     const Eigen::Vector2i& start,
                                                     const Eigen::Vector2i& goal);

/// Cost of a cell path with the search's step costs, metres.
float cell_path_cost(const OccupancyGrid& grid, const std::vector<Eigen::Vector2i>& cells);

/// Grid distance from one cell to every cell (infinity where unreachable), same moves as astar.
struct DistanceField {
  int nx = 0, ny = 0;
  std::vector<float> distance;  ///< [ny][nx], metres
  float at(int i, int j) const { return distance[static_cast<size_t>(j) * nx + i]; }
};
DistanceField distance_field(const OccupancyGrid& grid, const Eigen::Vector2i& start);

/// A label per cell ([ny][nx]): -1 where blocked, else the number of its connected region, so
/// two free cells share a label exactly when astar finds a path between them (same moves).
std::vector<int32_t> connected_regions(const OccupancyGrid& grid);

/// A polyline in world xy.
struct Path {
  std::vector<Eigen::Vector2f> points;  ///< starts at the start, ends at the goal
  float length = 0.f;                   ///< metres
};

/// Shortcuts a cell path: keeps a vertex only where the straight segment from the last kept vertex
/// would leave free space (OccupancyGrid::segment_free). The ends are replaced by the exact start
/// and goal points.
Path smooth_path(const OccupancyGrid& grid, const std::vector<Eigen::Vector2i>& cells,
                 const Eigen::Vector2f& start, const Eigen::Vector2f& goal);

/// A* then smoothing; nullopt when no path exists.
std::optional<Path> plan_path(const OccupancyGrid& grid, const Eigen::Vector2f& start,
                              const Eigen::Vector2f& goal);

float polyline_length(const std::vector<Eigen::Vector2f>& points);

/// The centre of the free cell nearest to p among those within `reach` metres of p's cell in x
/// and in y (p itself when its cell is free), or nullopt when there is none: where a drone inside
/// the inflated margin heads first.
std::optional<Eigen::Vector2f> nearest_free(const OccupancyGrid& grid, const Eigen::Vector2f& p,
                                            float reach);

}  // namespace skytopia::nav
