#include "engine/nav/flight_map.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "engine/scene/distance_transform.h"

namespace skytopia::nav {

FlightMap::FlightMap(const Eigen::Vector2f& centre, float half_extent, FlightMapOptions options)
    : options_(options) {
  SKY_DEMAND(options_.cell > 0.f && half_extent > 0.f && options_.bearings > 0);
  n_ = 2 * static_cast<int>(std::ceil(half_extent / options_.cell)) + 1;
  origin_ = centre - Eigen::Vector2f::Constant(options_.cell * static_cast<float>(n_ / 2));
  score_.assign(static_cast<size_t>(n_) * n_, 0);
}

Eigen::Vector2i FlightMap::cell_of(const Eigen::Vector2f& p) const {
  return nearest_cell(p, origin_, options_.cell, n_, n_);
}

void FlightMap::add(const Eigen::Vector2i& c, int delta) {
  if (!inside(c.x(), c.y())) return;
  int8_t& s = score_[static_cast<size_t>(c.y()) * n_ + c.x()];
  s = static_cast<int8_t>(std::clamp(s + delta, options_.min_score, options_.max_score));
}

namespace {

// Sorted, without repeats, and without the cells of `except` (sorted too).
std::vector<Eigen::Vector2i> unique_cells(std::vector<Eigen::Vector2i> cells,
                                          const std::vector<Eigen::Vector2i>& except = {}) {
  const auto before = [](const Eigen::Vector2i& a, const Eigen::Vector2i& b) {
    return a.y() < b.y() || (a.y() == b.y() && a.x() < b.x());
  };
  std::sort(cells.begin(), cells.end(), before);
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  std::vector<Eigen::Vector2i> out;
  std::set_difference(cells.begin(), cells.end(), except.begin(), except.end(),
                      std::back_inserter(out), before);
  return out;
}

}  // namespace

void FlightMap::add_view(const std::vector<Eigen::Vector2f>& points,
                         const Eigen::Vector2f& position, float yaw, float half_fov) {
  const Eigen::Rotation2Df world_from_body(yaw);
  const int bins = options_.bearings;
  std::vector<float> nearest(bins, options_.carve_range);
  std::vector<Eigen::Vector2i> hits;
  for (const Eigen::Vector2f& p : points) {
    hits.push_back(cell_of(position + world_from_body * p));
    // Every ray that passes within a cell of the point stops before it.
    const float bearing = std::atan2(p.y(), p.x()), reach = std::atan2(options_.cell, p.norm());
    const auto bin = [&](float a) {
      return static_cast<int>(std::floor((a + half_fov) / (2 * half_fov) * bins));
    };
    for (int b = std::max(0, bin(bearing - reach)); b <= std::min(bins - 1, bin(bearing + reach));
         ++b)
      nearest[b] = std::min(nearest[b], p.norm());
  }
  hits = unique_cells(std::move(hits));
  std::vector<Eigen::Vector2i> seen_through;
  const float step = 0.5f * options_.cell;
  for (int b = 0; b < bins; ++b) {
    const float bearing = -half_fov + (static_cast<float>(b) + 0.5f) * 2 * half_fov / bins;
    const Eigen::Vector2f ray =
        world_from_body * Eigen::Vector2f(std::cos(bearing), std::sin(bearing));
    for (float t = 0.f; t < nearest[b] - options_.cell; t += step)
      seen_through.push_back(cell_of(position + t * ray));
  }
  for (const Eigen::Vector2i& c : unique_cells(std::move(seen_through), hits))
    add(c, -options_.miss);
  for (const Eigen::Vector2i& c : hits) add(c, options_.hit);
}

void FlightMap::clear(const Eigen::Vector2f& p, float radius) {
  const Eigen::Vector2i c = cell_of(p);
  const int r = static_cast<int>(std::ceil(radius / options_.cell));
  for (int j = c.y() - r; j <= c.y() + r; ++j)
    for (int i = c.x() - r; i <= c.x() + r; ++i) {
      const Eigen::Vector2f centre = origin_ + options_.cell * Eigen::Vector2f(i, j);
      if (inside(i, j) && (centre - p).norm() <= radius)
        score_[static_cast<size_t>(j) * n_ + i] = static_cast<int8_t>(options_.min_score);
    }
}

void FlightMap::forget() { std::fill(score_.begin(), score_.end(), 0); }

size_t FlightMap::occupied_cells() const {
  return static_cast<size_t>(
      std::count_if(score_.begin(), score_.end(), [](int8_t s) { return s > 0; }));
}

std::vector<float> FlightMap::clearance() const {
  std::vector<float> d(score_.size(), scene::kEdtFar);
  for (size_t c = 0; c < score_.size(); ++c)
    if (score_[c] > 0) d[c] = 0.f;
  scene::squared_distance_transform(&d, {n_, n_, 1}, /*threads=*/1);
  for (float& v : d) v = std::max(0.f, (std::sqrt(v) - 0.5f) * options_.cell);
  return d;
}

OccupancyGrid FlightMap::grid(float inflation) const { return grid(clearance(), inflation); }

OccupancyGrid FlightMap::grid(std::vector<float> clearance, float inflation) const {
  SKY_DEMAND(clearance.size() == score_.size());
  return OccupancyGrid(origin_, options_.cell, n_, n_, std::move(clearance), inflation);
}

}  // namespace skytopia::nav
