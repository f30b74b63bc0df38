// One episode between two points of a scene: what the episode sampler makes of each pair it keeps,
// and what the ground station makes of an operator's start and goal.
//
//   std::optional<eval::Episode> e = nav::plan_episode(scene.spec, grid, start_xy, goal_xy, yaw);
//   if (!e) ...;                                            // the goal is not reachable
//   Eigen::Vector2f s = *nav::random_start(grid, goal_xy, seed);   // a free start that reaches it
//
// The drone flies at the middle of the flight band. The reference path is the planner's smoothed
// path (nav/planner.h), its length the geodesic distance, and the subgoals (the image-goal views)
// lie every `subgoal_spacing` metres along it and at the goal, whose yaw is the last subgoal's.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "engine/eval/episode.h"
#include "engine/nav/occupancy_grid.h"
#include "engine/nav/planner.h"
#include "engine/scene/scene_folder.h"

namespace skytopia::nav {

/// Metres between image-goal subgoals along the reference path (the paper's appendix).
inline constexpr float kSubgoalSpacing = 2.f;
/// Free space that a start must have around it, m.
inline constexpr float kStartClearance = 0.5f;

/// The flight altitude episodes use: the middle of the band.
float flight_altitude(const scene::SceneSpec& spec);

/// Subgoals every `spacing` metres along a path (by arc length), yaw along the local tangent; the
/// last subgoal is at the goal with the last segment's heading.
std::vector<eval::Subgoal> subgoals_along(const std::vector<Eigen::Vector3f>& path, float spacing);

/// The episode along a planned path, from its first point to its last. Its id and seed are left
/// for the caller, and its difficulty unmeasured (nav/difficulty.h).
eval::Episode episode_along(const scene::SceneSpec& spec, const Path& path, float start_yaw,
                            float subgoal_spacing = kSubgoalSpacing);

/// The episode from `start` to `goal` on the grid; nullopt when no path joins them.
std::optional<eval::Episode> plan_episode(const scene::SceneSpec& spec, const OccupancyGrid& grid,
                                          const Eigen::Vector2f& start, const Eigen::Vector2f& goal,
                                          float start_yaw, float subgoal_spacing = kSubgoalSpacing);

/// A random free cell centre with `clearance` around it from which `goal` can be reached, drawn
/// from `seed`; nullopt when `attempts` draws find none.
std::optional<Eigen::Vector2f> random_start(const OccupancyGrid& grid, const Eigen::Vector2f& goal,
                                            uint64_t seed, float clearance = kStartClearance,
                                            int attempts = 10000);

}  // namespace skytopia::nav
