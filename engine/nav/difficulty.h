// How hard a navigation episode is, measured on the occupancy grid it was planned on.
//
//   nav::Difficulty d = nav::measure_difficulty(grid, episode);
//   if (nav::meets(d, nav::DifficultyLevel::kHard)) ...
//   eval::write_episodes(set, "ood.json");  // the sampler stores each measure in "info"
//
// The measures, as navigation benchmarks define them:
// - ratio: geodesic over euclidean distance (Habitat's);
// - line_blocked: the straight start-goal segment, swept by the body radius, meets an obstacle
//   somewhere in the flight band, i.e. the grid's clearance (the smallest SDF value over the band)
//   falls below the body radius at some point of it. A blind agent that flies at the goal hits it;
// - angle_over_length: the sum of the turning angles of the reference path divided by its length,
//   rad/m (FlightBench's AOL);
// - min_clearance: the smallest clearance along the reference path, m (in the spirit of
//   FlightBench's traversability obstruction: how tight the tightest passage is).
//
// Levels, each a condition on the measures (docs/evaluation.md, "Episode files"):
// - easy: the straight line is free;
// - medium: the straight line is blocked;
// - hard: blocked, and a detour of ratio >= 1.3 or a winding path of AOL >= 0.3 rad/m;
// - any: no condition.
#pragma once

#include <optional>
#include <string>

#include "engine/eval/episode.h"
#include "engine/nav/occupancy_grid.h"

namespace skytopia::nav {

/// The quadrotor's body radius (physics::QuadrotorParams::radius), m.
inline constexpr float kBodyRadius = 0.1f;

using eval::Difficulty;

enum class DifficultyLevel { kAny, kEasy, kMedium, kHard };

inline constexpr float kHardRatio = 1.3f;
inline constexpr float kHardAngleOverLength = 0.3f;

/// Measures `episode` (its ends, geodesic and reference path) on `grid`.
Difficulty measure_difficulty(const OccupancyGrid& grid, const eval::Episode& episode,
                              float body_radius = kBodyRadius);

/// Whether the straight segment a-b, swept by `body_radius`, meets an obstacle in the band.
bool line_blocked(const OccupancyGrid& grid, const Eigen::Vector2f& a, const Eigen::Vector2f& b,
                  float body_radius = kBodyRadius);

/// Sum of the absolute turning angles at a polyline's inner vertices over its length; 0 for a
/// polyline without length.
float angle_over_length(const std::vector<Eigen::Vector3f>& path);

bool meets(const Difficulty& d, DifficultyLevel level);

/// Means and shares over a set of episodes, for the sampler's summary and benchmark sidecars.
/// Episodes without measures (older files) count in `episodes` and the geodesic only.
struct DifficultySummary {
  size_t episodes = 0;
  size_t measured = 0;  ///< episodes with difficulty measures
  double mean_geodesic = 0.0;
  double mean_ratio = 0.0;
  double line_blocked = 0.0;  ///< share of the measured, 0..1
  double mean_angle_over_length = 0.0;
  double mean_min_clearance = 0.0;
  double near_straight = 0.0;  ///< share with ratio < 1.1, 0..1
};
DifficultySummary summarize(const std::vector<eval::Episode>& episodes);
/// One line: "mean geodesic 17.2 m, ratio 1.41, line blocked 83 %, AOL 0.21 rad/m, ...".
std::string describe(const DifficultySummary& s);

/// "easy", "medium", "hard" or "any"; nullopt for anything else.
std::optional<DifficultyLevel> parse_difficulty(const std::string& name);
const char* difficulty_name(DifficultyLevel level);

}  // namespace skytopia::nav
