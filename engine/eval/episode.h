// Navigation episodes and their JSON files, laid out like Habitat's PointNav datasets.
//
//   eval::EpisodeSet set = eval::read_episodes("ood.json");     // throws core::InputError
//   for (const eval::Episode& e : set.episodes) ...
//   eval::write_episodes(set, "ood.json");                      // atomic
//
// File layout (docs/evaluation.md, "Episode files"):
//   {"version": 1, "episodes": [{
//      "episode_id": "indoor-07/0003", "scene_id": "indoor-07",
//      "start_position": [x, y, z], "start_rotation": [w, x, y, z], "start_yaw": rad,
//      "goals": [{"position": [x, y, z], "radius": 0.5, "yaw": rad}],
//      "info": {"geodesic_distance": m, "euclidean_distance": m, "seed": n, "ratio": r,
//               "line_blocked": b, "angle_over_length": rad/m, "min_clearance": m},
//      "reference_path": [[x, y, z], ...],
//      "subgoals": [{"position": [x, y, z], "yaw": rad, "path_s": m}, ...]}]}
// and, when the episodes were sampled for a frozen benchmark, "catalogue_version": n at the top.
// The difficulty measures (nav/difficulty.h) are absent from files written before them.
// Habitat stores rotations x, y, z, w; this project stores every quaternion w, x, y, z (DESIGN.md).
// Positions are world-frame metres at the flight altitude. `reference_path` is the expert
// planner's smoothed path; its length is the geodesic distance, ℓ_i in SPL.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace skytopia::eval {

/// A pose along the reference path where an image-goal view is rendered.
struct Subgoal {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  float yaw = 0.f;     ///< radians, the path tangent's heading
  float path_s = 0.f;  ///< arc length along the reference path, m
};

/// How hard an episode is (nav::measure_difficulty says how each is measured).
struct Difficulty {
  float ratio = 1.f;              ///< geodesic / euclidean
  bool line_blocked = false;      ///< the straight start-goal segment meets an obstacle
  float angle_over_length = 0.f;  ///< turning of the reference path per metre, rad/m
  float min_clearance = 0.f;      ///< smallest clearance along the reference path, m
};

struct Episode {
  std::string episode_id;
  std::string scene_id;
  Eigen::Vector3f start_position = Eigen::Vector3f::Zero();
  float start_yaw = 0.f;
  Eigen::Vector3f goal_position = Eigen::Vector3f::Zero();
  float goal_yaw = 0.f;           ///< heading of the path's last segment (the goal view's yaw)
  float goal_radius = 0.5f;       ///< the success distance
  float geodesic_distance = 0.f;  ///< the planner's path length, ℓ_i
  float euclidean_distance = 0.f;
  uint64_t seed = 0;  ///< the sampler's seed for this episode
  std::vector<Eigen::Vector3f> reference_path;
  std::vector<Subgoal> subgoals;  ///< the last one is the goal view
  std::optional<Difficulty> difficulty;
};

struct EpisodeSet {
  std::vector<Episode> episodes;
  /// The scene catalogue's version the episodes were sampled on (scene::kCatalogueVersion), when
  /// the file says; eval refuses to fly them on scenes of another version.
  std::optional<int> catalogue_version;
};

/// Parses a whole file; `source` names it in errors. A malformed episode throws core::InputError
/// whose input is "<source>: episode <id or index>".
EpisodeSet parse_episodes(const std::string& text, const std::string& source);

/// Like parse_episodes, but keeps going: episodes that fail to parse are left out and their errors
/// (one line each, naming the episode) appended to `errors`. A file that is not JSON at all, or has
/// no "episodes" array, still throws.
EpisodeSet parse_episodes_lenient(const std::string& text, const std::string& source,
                                  std::vector<std::string>* errors);

std::string format_episodes(const EpisodeSet& set);

/// One episode as the object an episode file lists (compact JSON), and back: a recorded flight,
/// a job for a worker. `source` names it in errors.
std::string format_episode(const Episode& e);
Episode parse_episode(const std::string& text, const std::string& source);
EpisodeSet read_episodes(const std::string& path);
/// Written through a temporary file and a rename.
void write_episodes(const EpisodeSet& set, const std::string& path);

}  // namespace skytopia::eval
