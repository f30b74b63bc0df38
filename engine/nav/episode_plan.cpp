#include "engine/nav/episode_plan.h"

#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "engine/core/rng.h"

namespace skytopia::nav {
namespace {

// Heading of segment a-b in the horizontal plane, or `fallback` when it has no horizontal extent.
float heading(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float fallback) {
  const Eigen::Vector2f d = (b - a).head<2>();
  return d.squaredNorm() > 0.f ? std::atan2(d.y(), d.x()) : fallback;
}

}  // namespace

float flight_altitude(const scene::SceneSpec& spec) {
  return 0.5f * (spec.flight_z_min + spec.flight_z_max);
}

std::vector<eval::Subgoal> subgoals_along(const std::vector<Eigen::Vector3f>& path, float spacing) {
  SKY_DEMAND(spacing > 0.f);
  std::vector<eval::Subgoal> out;
  if (path.empty()) return out;
  std::vector<double> s(path.size(), 0.0);  // arc length at each vertex
  for (size_t k = 1; k < path.size(); ++k) {
    s[k] = s[k - 1] + static_cast<double>((path[k] - path[k - 1]).norm());
  }
  const double total = s.back();
  float yaw = 0.f;  // heading of the segment being walked, carried over degenerate ones
  size_t seg = 0;
  // s = m * spacing rather than a running sum, so long paths do not drift off the spacing.
  for (int m = 1;; ++m) {
    const double at = static_cast<double>(m) * spacing;
    if (at >= total) break;
    while (seg + 2 < path.size() && s[seg + 1] <= at) {
      yaw = heading(path[seg], path[seg + 1], yaw);
      ++seg;
    }
    yaw = heading(path[seg], path[seg + 1], yaw);
    const double len = s[seg + 1] - s[seg];
    const float t = len > 0.0 ? static_cast<float>((at - s[seg]) / len) : 0.f;
    out.push_back({path[seg] + t * (path[seg + 1] - path[seg]), yaw, static_cast<float>(at)});
  }
  for (size_t k = seg; k + 1 < path.size(); ++k) yaw = heading(path[k], path[k + 1], yaw);
  out.push_back({path.back(), yaw, static_cast<float>(total)});
  return out;
}

eval::Episode episode_along(const scene::SceneSpec& spec, const Path& path, float start_yaw,
                            float subgoal_spacing) {
  SKY_DEMAND(!path.points.empty());
  const float z = flight_altitude(spec);
  eval::Episode e;
  e.scene_id = spec.id;
  for (const Eigen::Vector2f& p : path.points) e.reference_path.emplace_back(p.x(), p.y(), z);
  e.start_position = e.reference_path.front();
  e.start_yaw = start_yaw;
  e.goal_position = e.reference_path.back();
  e.geodesic_distance = path.length;
  e.euclidean_distance = (path.points.back() - path.points.front()).norm();
  e.subgoals = subgoals_along(e.reference_path, subgoal_spacing);
  e.goal_yaw = e.subgoals.back().yaw;
  return e;
}

std::optional<eval::Episode> plan_episode(const scene::SceneSpec& spec, const OccupancyGrid& grid,
                                          const Eigen::Vector2f& start, const Eigen::Vector2f& goal,
                                          float start_yaw, float subgoal_spacing) {
  const std::optional<Path> path = plan_path(grid, start, goal);
  if (!path) return std::nullopt;
  return episode_along(spec, *path, start_yaw, subgoal_spacing);
}

std::optional<Eigen::Vector2f> random_start(const OccupancyGrid& grid, const Eigen::Vector2f& goal,
                                            uint64_t seed, float clearance, int attempts) {
  core::Rng rng(seed);
  for (int attempt = 0; attempt < attempts; ++attempt) {
    const Eigen::Vector2i c(rng.integer(0, grid.nx() - 1), rng.integer(0, grid.ny() - 1));
    if (!grid.free(c.x(), c.y()) || grid.clearance(c.x(), c.y()) < clearance) continue;
    const Eigen::Vector2f start = grid.centre(c.x(), c.y());
    if (plan_path(grid, start, goal)) return start;
  }
  return std::nullopt;
}

}  // namespace skytopia::nav
