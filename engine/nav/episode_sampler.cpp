#include "engine/nav/episode_sampler.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <sstream>

#include "engine/core/error.h"
#include "engine/core/rng.h"
#include "engine/nav/difficulty.h"
#include "engine/nav/planner.h"

namespace skytopia::nav {
namespace {

// The probability of keeping a near-straight episode of geodesic/euclidean `ratio`: the option
// when it is set, else Habitat's PointNav generator's 20 (ratio - 0.98)^2, which keeps almost none
// of the straightest (0.8% at ratio 1) and more as the ratio nears the threshold.
float keep_rate(const SamplerOptions& o, float ratio) {
  if (o.straight_keep >= 0.f) return o.straight_keep;
  const float d = std::max(0.f, ratio - 0.98f);
  return std::min(1.f, 20.f * d * d);
}

// Goals tried per start before drawing a new start: the start's distance field costs about as
// much as a few plans, so it is reused, but not so often that one start dominates an episode's
// attempts.
constexpr int kGoalsPerStart = 8;

// The grid distance overestimates the smoothed path by up to about 8% (octile moves against any
// heading), so goals are prefiltered on a range this much wider than the accepted one.
constexpr float kGridSlack = 1.2f;

std::string metres(float v) {
  std::ostringstream s;
  s << v << " m";
  return s.str();
}

void check_options(const SamplerOptions& o) {
  const auto bad = [](const std::string& problem) {
    throw core::InputError("sampler options", problem);
  };
  if (o.count < 0) bad("count must be at least 0");
  if (o.max_attempts_per_episode < 1) bad("max_attempts_per_episode must be at least 1");
  if (!(o.subgoal_spacing > 0.f)) bad("subgoal_spacing must be positive");
  if (!(o.inflation >= 0.f)) bad("inflation must be at least 0");
  if (!(o.min_clearance >= 0.f)) bad("min_clearance must be at least 0");
  if (!(o.min_geodesic >= 0.f) || !(o.max_geodesic >= 0.f)) bad("geodesic range must be >= 0");
  if (!(o.straight_keep <= 1.f)) bad("straight_keep must be at most 1 (negative: Habitat's rate)");
  if (!(o.min_ratio >= 1.f)) bad("min_ratio must be at least 1");
}

}  // namespace

void geodesic_range(const scene::Aabb& bounds, float* min_m, float* max_m) {
  const Eigen::Vector3f size = bounds.size().cwiseMax(0.f);
  const float diagonal = std::hypot(size.x(), size.y());
  *min_m = std::clamp(0.2f * diagonal, 2.f, 40.f);
  *max_m = std::clamp(0.75f * diagonal, 2.f, 40.f);
}

eval::EpisodeSet sample_episodes(const scene::Scene& scene, const OccupancyGrid& grid,
                                 const SamplerOptions& options) {
  check_options(options);
  const scene::SceneSpec& spec = scene.spec;
  float lo = 0.f, hi = 0.f;
  geodesic_range(spec.bounds, &lo, &hi);
  if (options.min_geodesic > 0.f) lo = options.min_geodesic;
  if (options.max_geodesic > 0.f) hi = options.max_geodesic;
  if (lo > hi) {
    throw core::InputError("sampler options",
                           "geodesic range [" + metres(lo) + ", " + metres(hi) + "] is empty");
  }

  std::vector<Eigen::Vector2i> candidates;  // in index order, so draws are reproducible
  for (int j = 0; j < grid.ny(); ++j) {
    for (int i = 0; i < grid.nx(); ++i) {
      if (grid.free(i, j) && grid.clearance(i, j) >= options.min_clearance) {
        candidates.emplace_back(i, j);
      }
    }
  }
  eval::EpisodeSet set;
  if (options.count == 0) return set;
  if (candidates.empty()) {
    throw core::InputError(spec.id, "no free cell in the flight band has a clearance of " +
                                        metres(options.min_clearance) +
                                        " or more, so no episode can start there");
  }

  const core::Rng seeds(options.seed);
  set.episodes.reserve(static_cast<size_t>(options.count));
  for (int index = 0; index < options.count; ++index) {
    // Each episode draws from its own stream, so episode k is the same whatever the count.
    const uint64_t episode_seed = seeds.fork(static_cast<uint64_t>(index)).next();
    core::Rng rng(episode_seed);
    std::optional<eval::Episode> episode;
    int attempts = 0;
    while (!episode && attempts < options.max_attempts_per_episode) {
      const Eigen::Vector2i start =
          candidates[static_cast<size_t>(rng.integer(0, static_cast<int>(candidates.size()) - 1))];
      const DistanceField field = distance_field(grid, start);
      std::vector<Eigen::Vector2i> goals;
      for (const Eigen::Vector2i& c : candidates) {
        const float d = field.at(c.x(), c.y());
        if (d >= lo && d <= hi * kGridSlack) goals.push_back(c);
      }
      if (goals.empty()) {
        ++attempts;
        continue;
      }
      for (int g = 0; g < kGoalsPerStart && !episode && attempts < options.max_attempts_per_episode;
           ++g, ++attempts) {
        const Eigen::Vector2i goal =
            goals[static_cast<size_t>(rng.integer(0, static_cast<int>(goals.size()) - 1))];
        const Eigen::Vector2f a = grid.centre(start.x(), start.y());
        const Eigen::Vector2f b = grid.centre(goal.x(), goal.y());
        const float euclidean = (b - a).norm();
        // Habitat's rule: most near-straight episodes are dropped, as they test little beyond
        // flying forwards, but a few are kept so that the set still contains easy ones. The
        // smoothed path is never longer than the grid path, so the grid ratio bounds the true one
        // from above: a pair that is near-straight on the grid is first kept at the (higher) rate
        // of its grid ratio before planning, then at the ratio of the two rates, which keeps it
        // at exactly the rate of its true ratio. In open scenes most pairs end here unplanned.
        const float grid_ratio = field.at(goal.x(), goal.y()) / euclidean;
        const bool surely_straight = grid_ratio < options.min_ratio * (1.f - 1e-4f);
        const float upper = surely_straight ? keep_rate(options, grid_ratio) : 1.f;
        if (surely_straight && !rng.chance(upper)) continue;
        // The difficulty's line test is cheap beside a plan, so it goes first.
        const bool blocked = line_blocked(grid, a, b);
        if ((options.difficulty == DifficultyLevel::kEasy && blocked) ||
            (options.difficulty >= DifficultyLevel::kMedium && !blocked))
          continue;
        const std::optional<Path> path = plan_path(grid, a, b);
        if (!path || path->length < lo || path->length > hi) continue;
        const float ratio = path->length / euclidean;
        if (ratio < options.min_ratio && !rng.chance(keep_rate(options, ratio) / upper)) continue;
        float yaw = rng.uniform(-std::numbers::pi_v<float>, std::numbers::pi_v<float>);
        // The float draw can round up to the open end.
        if (yaw >= std::numbers::pi_v<float>) yaw = -std::numbers::pi_v<float>;
        eval::Episode e = episode_along(spec, *path, yaw, options.subgoal_spacing);
        char id[16];
        std::snprintf(id, sizeof(id), "%04d", index);
        e.episode_id = spec.id + "/" + id;
        e.seed = episode_seed;
        e.difficulty = measure_difficulty(grid, e);
        if (!meets(*e.difficulty, options.difficulty)) continue;
        episode = std::move(e);
      }
    }
    if (!episode) {
      throw core::InputError(
          spec.id, "found no episode " + std::to_string(index) + " within " +
                       std::to_string(options.max_attempts_per_episode) + " attempts (difficulty " +
                       difficulty_name(options.difficulty) + ", geodesic " + metres(lo) + " to " +
                       metres(hi) + ", clearance " + metres(options.min_clearance) + ", " +
                       std::to_string(candidates.size()) + " start cells)");
    }
    set.episodes.push_back(std::move(*episode));
  }
  return set;
}

eval::EpisodeSet sample_episodes(const scene::Scene& scene, const SamplerOptions& options) {
  if (scene.sdf.empty()) throw core::InputError(scene.spec.id, "the scene has no SDF");
  check_options(options);
  const OccupancyGrid grid =
      OccupancyGrid::from_sdf(scene.sdf, scene.spec.bounds, scene.spec.flight_z_min,
                              scene.spec.flight_z_max, options.inflation);
  return sample_episodes(scene, grid, options);
}

}  // namespace skytopia::nav
