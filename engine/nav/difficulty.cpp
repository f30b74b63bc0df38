#include "engine/nav/difficulty.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace skytopia::nav {
namespace {

// Points along a-b, spaced at most a quarter cell apart, ends included. Callers pass points in
// the grid's scene; the step count is capped so that a wild input cannot overflow it.
template <typename F>
void walk(const Eigen::Vector2f& a, const Eigen::Vector2f& b, float cell, F&& visit) {
  const double n = std::ceil(static_cast<double>((b - a).norm()) / (0.25 * cell));
  const int steps = static_cast<int>(std::clamp(n, 1.0, 1e7));
  for (int k = 0; k <= steps; ++k) visit(a + (b - a) * (static_cast<float>(k) / steps));
}

}  // namespace

bool line_blocked(const OccupancyGrid& grid, const Eigen::Vector2f& a, const Eigen::Vector2f& b,
                  float body_radius) {
  if (!a.allFinite() || !b.allFinite()) return true;
  bool blocked = false;
  walk(a, b, grid.cell(),
       [&](const Eigen::Vector2f& p) { blocked = blocked || grid.clearance_at(p) < body_radius; });
  return blocked;
}

float angle_over_length(const std::vector<Eigen::Vector3f>& path) {
  double turning = 0.0, length = 0.0;
  for (size_t k = 1; k < path.size(); ++k) {
    const Eigen::Vector2f d = (path[k] - path[k - 1]).head<2>();
    length += d.norm();
    if (k + 1 == path.size()) break;
    const Eigen::Vector2f e = (path[k + 1] - path[k]).head<2>();
    if (d.squaredNorm() == 0.f || e.squaredNorm() == 0.f) continue;
    double turn = std::atan2(e.y(), e.x()) - std::atan2(d.y(), d.x());
    turn = std::remainder(turn, 2.0 * std::numbers::pi);
    turning += std::abs(turn);
  }
  return length > 0.0 ? static_cast<float>(turning / length) : 0.f;
}

Difficulty measure_difficulty(const OccupancyGrid& grid, const eval::Episode& e,
                              float body_radius) {
  Difficulty d;
  const Eigen::Vector2f a = e.start_position.head<2>(), b = e.goal_position.head<2>();
  d.ratio = e.euclidean_distance > 0.f ? e.geodesic_distance / e.euclidean_distance : 1.f;
  d.line_blocked = line_blocked(grid, a, b, body_radius);
  d.angle_over_length = angle_over_length(e.reference_path);
  float lowest = grid.clearance_at(a);
  for (size_t k = 1; k < e.reference_path.size(); ++k)
    walk(e.reference_path[k - 1].head<2>(), e.reference_path[k].head<2>(), grid.cell(),
         [&](const Eigen::Vector2f& p) { lowest = std::min(lowest, grid.clearance_at(p)); });
  d.min_clearance = lowest;
  return d;
}

bool meets(const Difficulty& d, DifficultyLevel level) {
  switch (level) {
    case DifficultyLevel::kAny:
      return true;
    case DifficultyLevel::kEasy:
      return !d.line_blocked;
    case DifficultyLevel::kMedium:
      return d.line_blocked;
    case DifficultyLevel::kHard:
      return d.line_blocked &&
             (d.ratio >= kHardRatio || d.angle_over_length >= kHardAngleOverLength);
  }
  return false;
}

DifficultySummary summarize(const std::vector<eval::Episode>& episodes) {
  DifficultySummary s;
  s.episodes = episodes.size();
  for (const eval::Episode& e : episodes) {
    s.mean_geodesic += e.geodesic_distance;
    if (!e.difficulty) continue;
    const Difficulty& d = *e.difficulty;
    ++s.measured;
    s.mean_ratio += d.ratio;
    s.line_blocked += d.line_blocked ? 1.0 : 0.0;
    s.mean_angle_over_length += d.angle_over_length;
    s.mean_min_clearance += d.min_clearance;
    s.near_straight += d.ratio < 1.1f ? 1.0 : 0.0;
  }
  if (s.episodes) s.mean_geodesic /= static_cast<double>(s.episodes);
  if (s.measured) {
    const double n = static_cast<double>(s.measured);
    for (double* v : {&s.mean_ratio, &s.line_blocked, &s.mean_angle_over_length,
                      &s.mean_min_clearance, &s.near_straight})
      *v /= n;
  }
  return s;
}

std::string describe(const DifficultySummary& s) {
  char line[256];
  std::snprintf(line, sizeof(line),
                "mean geodesic %.1f m, ratio %.2f, line blocked %.0f %%, AOL %.2f rad/m, "
                "min clearance %.2f m, near-straight %.0f %%",
                s.mean_geodesic, s.mean_ratio, 100.0 * s.line_blocked, s.mean_angle_over_length,
                s.mean_min_clearance, 100.0 * s.near_straight);
  return line;
}

std::optional<DifficultyLevel> parse_difficulty(const std::string& name) {
  for (DifficultyLevel l : {DifficultyLevel::kAny, DifficultyLevel::kEasy, DifficultyLevel::kMedium,
                            DifficultyLevel::kHard})
    if (name == difficulty_name(l)) return l;
  return std::nullopt;
}

const char* difficulty_name(DifficultyLevel level) {
  switch (level) {
    case DifficultyLevel::kAny:
      return "any";
    case DifficultyLevel::kEasy:
      return "easy";
    case DifficultyLevel::kMedium:
      return "medium";
    case DifficultyLevel::kHard:
      return "hard";
  }
  return "any";
}

}  // namespace skytopia::nav
