// Samples navigation episodes: start-goal pairs that are mutually reachable in free space.
//
//   nav::SamplerOptions o;  o.count = 100;  o.seed = 7;
//   eval::EpisodeSet set = nav::sample_episodes(scene, o);   // needs scene.spec and scene.sdf
//
// As Habitat's PointNav generator: starts and goals lie in free space with a minimum clearance,
// the geodesic distance (the smoothed planner path) lies in a range set by the scene's size, and
// near-straight episodes (geodesic / euclidean < min_ratio) are rejected, except for a small
// fraction kept with Habitat's probability 20 (ratio - 0.98)^2 (or straight_keep, when set).
// Episodes fly at the middle of the flight band. Each gets its difficulty measures
// (nav/difficulty.h), and with `difficulty` set only episodes of that level are kept. The same
// scene and seed give the same episodes, bit for bit.
#pragma once

#include <cstdint>
#include <string>

#include "engine/eval/episode.h"
#include "engine/nav/difficulty.h"
#include "engine/nav/episode_plan.h"
#include "engine/nav/occupancy_grid.h"
#include "engine/scene/scene_folder.h"

namespace skytopia::nav {

struct SamplerOptions {
  int count = 100;
  uint64_t seed = 0;
  float inflation = kDefaultInflation;
  float min_clearance = kStartClearance;  ///< at the start and the goal, m
  float min_geodesic = 0.f;               ///< 0: chosen from the scene size (see geodesic_range)
  float max_geodesic = 0.f;               ///< 0: chosen from the scene size
  float min_ratio = 1.1f;                 ///< geodesic / euclidean below this is "near-straight"
  /// Probability of keeping a near-straight episode; negative: Habitat's 20 (ratio - 0.98)^2.
  float straight_keep = -1.f;
  float subgoal_spacing = kSubgoalSpacing;  ///< metres between image-goal subgoals along the path
  /// Episodes must meet this level (nav/difficulty.h); every episode's measures are stored.
  DifficultyLevel difficulty = DifficultyLevel::kAny;
  int max_attempts_per_episode = 5000;
};

/// The geodesic range used when the options leave it at 0: [0.2, 0.75] of the bounds' horizontal
/// diagonal, clamped to [2, 40] m.
void geodesic_range(const scene::Aabb& bounds, float* min_m, float* max_m);

/// Throws core::InputError naming the scene when it cannot yield `count` episodes.
eval::EpisodeSet sample_episodes(const scene::Scene& scene, const OccupancyGrid& grid,
                                 const SamplerOptions& options);
eval::EpisodeSet sample_episodes(const scene::Scene& scene, const SamplerOptions& options);

}  // namespace skytopia::nav
