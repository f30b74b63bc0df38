#include "engine/nav/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "engine/core/error.h"

namespace skytopia::nav {

OccupancyGrid OccupancyGrid::from_sdf(const scene::Sdf& sdf, const scene::Aabb& bounds, float z_min,
                                      float z_max, float inflation) {
  // scene::band_clearance is what scene::navigable_area counts, so the two agree cell for cell. A
  // band that holds no node leaves every column blocked with zero clearance.
  scene::BandClearance band = scene::band_clearance(sdf, bounds, z_min, z_max);
  OccupancyGrid g;
  g.cell_ = band.cell;
  g.inflation_ = inflation;
  g.nx_ = band.nx;
  g.ny_ = band.ny;
  g.origin_ = band.origin;
  g.free_.assign(band.clearance.size(), 0);
  for (size_t c = 0; c < band.clearance.size(); ++c)
    g.free_[c] = band.band_has_nodes && band.clearance[c] >= inflation ? 1 : 0;
  g.clearance_ = std::move(band.clearance);
  return g;
}

OccupancyGrid::OccupancyGrid(Eigen::Vector2f origin, float cell, int nx, int ny,
                             std::vector<float> clearance, float inflation)
    : origin_(origin),
      cell_(cell),
      nx_(nx),
      ny_(ny),
      inflation_(inflation),
      clearance_(std::move(clearance)) {
  SKY_DEMAND(cell > 0.f && nx >= 0 && ny >= 0);
  SKY_DEMAND(clearance_.size() == static_cast<size_t>(nx) * static_cast<size_t>(ny));
  free_.resize(clearance_.size());
  for (size_t c = 0; c < clearance_.size(); ++c) free_[c] = clearance_[c] >= inflation ? 1 : 0;
}

Eigen::Vector2i nearest_cell(const Eigen::Vector2f& p, const Eigen::Vector2f& origin, float cell,
                             int nx, int ny) {
  // Clamped to a range well outside the grid so that far-away or non-finite points land on some
  // cell that `inside` rejects, instead of overflowing the integer conversion.
  const auto axis = [&](float v, float org, int n) {
    const double u = std::floor((static_cast<double>(v) - org) / cell + 0.5);
    if (std::isnan(u)) return -1;
    return static_cast<int>(std::clamp(u, -1.0, static_cast<double>(n)));
  };
  return {axis(p.x(), origin.x(), nx), axis(p.y(), origin.y(), ny)};
}

Eigen::Vector2i OccupancyGrid::cell_of(const Eigen::Vector2f& p) const {
  return nearest_cell(p, origin_, cell_, nx_, ny_);
}

bool OccupancyGrid::free_at(const Eigen::Vector2f& p) const {
  const Eigen::Vector2i c = cell_of(p);
  return free(c.x(), c.y());
}

float OccupancyGrid::clearance_at(const Eigen::Vector2f& p) const {
  const Eigen::Vector2i c = cell_of(p);
  return inside(c.x(), c.y()) ? clearance(c.x(), c.y()) : 0.f;
}

bool OccupancyGrid::segment_free(const Eigen::Vector2f& a, const Eigen::Vector2f& b) const {
  if (!a.allFinite() || !b.allFinite()) return false;
  // In cell units, shifted by half a cell, cell (i, j) is the closed square [i, i+1] x [j, j+1].
  // The segment is walked one cell column at a time: within column i it spans an exact y range,
  // and every row whose square meets that range is touched. Squares are closed and the ranges
  // padded, so a segment through a corner also touches the two cells beside it (as a diagonal A*
  // move requires both side cells free) and rounding never drops a cell.
  constexpr double kPad = 1e-6;
  const double ax = (static_cast<double>(a.x()) - origin_.x()) / cell_ + 0.5;
  const double ay = (static_cast<double>(a.y()) - origin_.y()) / cell_ + 0.5;
  const double bx = (static_cast<double>(b.x()) - origin_.x()) / cell_ + 0.5;
  const double by = (static_cast<double>(b.y()) - origin_.y()) / cell_ + 0.5;
  const double x_lo = std::min(ax, bx) - kPad, x_hi = std::max(ax, bx) + kPad;
  const double y_lo = std::min(ay, by) - kPad, y_hi = std::max(ay, by) + kPad;
  // Any touched cell outside the grid is not free; checking the bounding box first also keeps
  // the integer conversions below in range.
  if (x_lo < 0.0 || y_lo < 0.0 || x_hi >= nx_ || y_hi >= ny_) return false;
  const int i_first = static_cast<int>(std::floor(x_lo));
  const int i_last = static_cast<int>(std::floor(x_hi));
  const double dx = bx - ax;
  const double slope = dx != 0.0 ? (by - ay) / dx : 0.0;
  const bool vertical = std::abs(dx) <= kPad;
  for (int i = i_first; i <= i_last; ++i) {
    double lo = y_lo, hi = y_hi;
    if (!vertical) {
      const double x0 = std::max(static_cast<double>(i), std::min(ax, bx));
      const double x1 = std::min(static_cast<double>(i + 1), std::max(ax, bx));
      const double y0 = ay + (x0 - ax) * slope, y1 = ay + (x1 - ax) * slope;
      lo = std::max(y_lo, std::min(y0, y1) - kPad);
      hi = std::min(y_hi, std::max(y0, y1) + kPad);
    }
    const int j_first = static_cast<int>(std::floor(lo));
    const int j_last = static_cast<int>(std::floor(hi));
    for (int j = j_first; j <= j_last; ++j) {
      if (!free(i, j)) return false;
    }
  }
  return true;
}

size_t OccupancyGrid::free_cells() const {
  return static_cast<size_t>(std::count(free_.begin(), free_.end(), uint8_t{1}));
}

}  // namespace skytopia::nav
