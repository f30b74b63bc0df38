// The episode sampler on a generated catalogue scene: every episode must be flyable on the grid,
// within the asked range, reproducible from its seed, and the near-straight rule must hold.
#include "engine/nav/episode_sampler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>

#include "engine/core/error.h"
#include "engine/nav/planner.h"
#include "engine/scene/scene_generator.h"

namespace skytopia::nav {
namespace {

std::vector<Eigen::Vector2f> xy(const std::vector<Eigen::Vector3f>& path) {
  std::vector<Eigen::Vector2f> out;
  for (const Eigen::Vector3f& p : path) out.push_back(p.head<2>());
  return out;
}

void expect_same(const eval::Episode& a, const eval::Episode& b) {
  EXPECT_EQ(a.episode_id, b.episode_id);
  EXPECT_EQ(a.scene_id, b.scene_id);
  EXPECT_EQ(a.start_position, b.start_position);
  EXPECT_EQ(a.start_yaw, b.start_yaw);
  EXPECT_EQ(a.goal_position, b.goal_position);
  EXPECT_EQ(a.goal_yaw, b.goal_yaw);
  EXPECT_EQ(a.goal_radius, b.goal_radius);
  EXPECT_EQ(a.geodesic_distance, b.geodesic_distance);
  EXPECT_EQ(a.euclidean_distance, b.euclidean_distance);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.reference_path, b.reference_path);
  ASSERT_EQ(a.subgoals.size(), b.subgoals.size());
  for (size_t k = 0; k < a.subgoals.size(); ++k) {
    EXPECT_EQ(a.subgoals[k].position, b.subgoals[k].position);
    EXPECT_EQ(a.subgoals[k].yaw, b.subgoals[k].yaw);
    EXPECT_EQ(a.subgoals[k].path_s, b.subgoals[k].path_s);
  }
}

class EpisodeSampler : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = std::make_unique<scene::Scene>(scene::generate_scene(*scene::find_scene("indoor-01")));
    const scene::SceneSpec& spec = scene_->spec;
    grid_ = std::make_unique<OccupancyGrid>(OccupancyGrid::from_sdf(
        scene_->sdf, spec.bounds, spec.flight_z_min, spec.flight_z_max, kDefaultInflation));
  }
  static void TearDownTestSuite() {
    scene_.reset();
    grid_.reset();
  }
  static SamplerOptions options(uint64_t seed) {
    SamplerOptions o;
    o.count = 10;
    o.seed = seed;
    o.subgoal_spacing = 1.5f;
    return o;
  }

  static std::unique_ptr<scene::Scene> scene_;
  static std::unique_ptr<OccupancyGrid> grid_;
};

std::unique_ptr<scene::Scene> EpisodeSampler::scene_;
std::unique_ptr<OccupancyGrid> EpisodeSampler::grid_;

TEST_F(EpisodeSampler, EpisodesAreFlyableAndWithinTheRange) {
  const SamplerOptions o = options(5);
  const eval::EpisodeSet set = sample_episodes(*scene_, *grid_, o);
  ASSERT_EQ(set.episodes.size(), 10u);
  float lo = 0.f, hi = 0.f;
  geodesic_range(scene_->spec.bounds, &lo, &hi);
  const float z = flight_altitude(scene_->spec);
  for (size_t n = 0; n < set.episodes.size(); ++n) {
    const eval::Episode& e = set.episodes[n];
    SCOPED_TRACE(e.episode_id);
    char id[32];
    std::snprintf(id, sizeof(id), "indoor-01/%04zu", n);
    EXPECT_EQ(e.episode_id, id);
    EXPECT_EQ(e.scene_id, "indoor-01");
    for (const Eigen::Vector3f& p : {e.start_position, e.goal_position}) {
      EXPECT_TRUE(grid_->free_at(p.head<2>()));
      EXPECT_GE(grid_->clearance_at(p.head<2>()), o.min_clearance);
      EXPECT_EQ(p.z(), z);
    }
    EXPECT_GE(e.geodesic_distance, lo);
    EXPECT_LE(e.geodesic_distance, hi);
    EXPECT_GE(e.geodesic_distance, e.euclidean_distance * (1.f - 1e-6f));
    EXPECT_FLOAT_EQ(e.euclidean_distance, (e.goal_position - e.start_position).norm());
    EXPECT_GE(e.start_yaw, -std::numbers::pi_v<float>);
    EXPECT_LT(e.start_yaw, std::numbers::pi_v<float>);
    EXPECT_EQ(e.goal_radius, 0.5f);

    ASSERT_GE(e.reference_path.size(), 2u);
    EXPECT_EQ(e.reference_path.front(), e.start_position);
    EXPECT_EQ(e.reference_path.back(), e.goal_position);
    const std::vector<Eigen::Vector2f> path = xy(e.reference_path);
    for (size_t k = 1; k < path.size(); ++k) {
      EXPECT_TRUE(grid_->segment_free(path[k - 1], path[k])) << "segment " << k;
      EXPECT_EQ(e.reference_path[k].z(), z);
    }
    EXPECT_FLOAT_EQ(e.geodesic_distance, polyline_length(path));
    const Eigen::Vector2f last = path.back() - path[path.size() - 2];
    EXPECT_FLOAT_EQ(e.goal_yaw, std::atan2(last.y(), last.x()));

    ASSERT_FALSE(e.subgoals.empty());
    for (size_t k = 0; k + 1 < e.subgoals.size(); ++k) {
      EXPECT_FLOAT_EQ(e.subgoals[k].path_s, static_cast<float>(k + 1) * o.subgoal_spacing);
    }
    // As many as fit strictly before the goal, then the goal itself.
    EXPECT_LT(static_cast<float>(e.subgoals.size() - 1) * o.subgoal_spacing, e.geodesic_distance);
    EXPECT_GE(static_cast<float>(e.subgoals.size()) * o.subgoal_spacing, e.geodesic_distance);
    EXPECT_EQ(e.subgoals.back().position, e.goal_position);
    EXPECT_FLOAT_EQ(e.subgoals.back().path_s, e.geodesic_distance);
    EXPECT_EQ(e.subgoals.back().yaw, e.goal_yaw);
  }
}

TEST_F(EpisodeSampler, SameSeedSameSetOtherSeedOtherStarts) {
  const eval::EpisodeSet a = sample_episodes(*scene_, *grid_, options(9));
  const eval::EpisodeSet b = sample_episodes(*scene_, options(9));  // builds its own grid
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  for (size_t n = 0; n < a.episodes.size(); ++n) expect_same(a.episodes[n], b.episodes[n]);

  const eval::EpisodeSet c = sample_episodes(*scene_, *grid_, options(10));
  int different = 0;
  for (size_t n = 0; n < a.episodes.size(); ++n) {
    different += a.episodes[n].start_position != c.episodes[n].start_position ? 1 : 0;
    EXPECT_NE(a.episodes[n].seed, c.episodes[n].seed);
  }
  EXPECT_GE(different, 9);
}

TEST_F(EpisodeSampler, EachEpisodeDependsOnlyOnTheSeedAndItsIndex) {
  SamplerOptions few = options(9);
  few.count = 3;
  const eval::EpisodeSet a = sample_episodes(*scene_, *grid_, few);
  const eval::EpisodeSet b = sample_episodes(*scene_, *grid_, options(9));
  ASSERT_EQ(a.episodes.size(), 3u);
  for (size_t n = 0; n < a.episodes.size(); ++n) expect_same(a.episodes[n], b.episodes[n]);
}

TEST_F(EpisodeSampler, WithoutStraightKeepEveryEpisodeBends) {
  SamplerOptions o = options(3);
  o.straight_keep = 0.f;
  // indoor-01 is one open room with furniture: only a few percent of its pairs bend that much.
  o.max_attempts_per_episode = 5000;
  for (const eval::Episode& e : sample_episodes(*scene_, *grid_, o).episodes) {
    EXPECT_GE(e.geodesic_distance / e.euclidean_distance, o.min_ratio) << e.episode_id;
    EXPECT_GT(e.reference_path.size(), 2u) << e.episode_id;
  }
}

TEST_F(EpisodeSampler, ExplicitRangeIsHonoured) {
  SamplerOptions o = options(4);
  o.min_geodesic = 3.f;
  o.max_geodesic = 5.f;
  for (const eval::Episode& e : sample_episodes(*scene_, *grid_, o).episodes) {
    EXPECT_GE(e.geodesic_distance, 3.f);
    EXPECT_LE(e.geodesic_distance, 5.f);
  }
}

TEST_F(EpisodeSampler, EveryEpisodeIsMeasuredAndTheLevelIsHonoured) {
  for (DifficultyLevel level : {DifficultyLevel::kAny, DifficultyLevel::kEasy,
                                DifficultyLevel::kMedium, DifficultyLevel::kHard}) {
    SCOPED_TRACE(difficulty_name(level));
    SamplerOptions o = options(17);
    o.count = 6;
    o.difficulty = level;
    const eval::EpisodeSet set = sample_episodes(*scene_, *grid_, o);
    ASSERT_EQ(set.episodes.size(), 6u);
    for (const eval::Episode& e : set.episodes) {
      ASSERT_TRUE(e.difficulty);
      // What is stored is what the grid measures, and it meets the level.
      const Difficulty d = measure_difficulty(*grid_, e);
      EXPECT_EQ(e.difficulty->line_blocked, d.line_blocked);
      EXPECT_EQ(e.difficulty->ratio, d.ratio);
      EXPECT_EQ(e.difficulty->min_clearance, d.min_clearance);
      EXPECT_TRUE(meets(d, level));
      EXPECT_GE(d.min_clearance, kDefaultInflation - 0.05f);  // the expert's path stays free
    }
  }
}

TEST_F(EpisodeSampler, ImpossibleRequestsThrowNamingTheScene) {
  SamplerOptions o = options(1);
  o.min_clearance = 50.f;
  try {
    sample_episodes(*scene_, *grid_, o);
    FAIL() << "expected core::InputError";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.input(), "indoor-01");
  }
  // Reachable cells exist, but none so far away: the attempt budget runs out.
  o = options(1);
  o.min_geodesic = 500.f;
  o.max_geodesic = 600.f;
  o.max_attempts_per_episode = 5;
  EXPECT_THROW(sample_episodes(*scene_, *grid_, o), core::InputError);
  o = options(1);
  o.subgoal_spacing = 0.f;
  EXPECT_THROW(sample_episodes(*scene_, *grid_, o), core::InputError);
}

TEST(SubgoalsAlong, SpacedByArcLengthWithTheLocalHeading) {
  const std::vector<Eigen::Vector3f> path = {{0.f, 0.f, 1.f}, {3.f, 0.f, 1.f}, {3.f, 4.f, 1.f}};
  const std::vector<eval::Subgoal> s = subgoals_along(path, 2.f);
  ASSERT_EQ(s.size(), 4u);
  const float half_pi = 0.5f * std::numbers::pi_v<float>;
  EXPECT_TRUE(s[0].position.isApprox(Eigen::Vector3f(2.f, 0.f, 1.f)));
  EXPECT_FLOAT_EQ(s[0].yaw, 0.f);
  EXPECT_FLOAT_EQ(s[0].path_s, 2.f);
  EXPECT_TRUE(s[1].position.isApprox(Eigen::Vector3f(3.f, 1.f, 1.f)));
  EXPECT_FLOAT_EQ(s[1].yaw, half_pi);
  EXPECT_TRUE(s[2].position.isApprox(Eigen::Vector3f(3.f, 3.f, 1.f)));
  EXPECT_FLOAT_EQ(s[2].path_s, 6.f);
  EXPECT_EQ(s[3].position, path.back());
  EXPECT_FLOAT_EQ(s[3].yaw, half_pi);
  EXPECT_FLOAT_EQ(s[3].path_s, 7.f);
}

TEST(SubgoalsAlong, NoSubgoalDuplicatesTheGoal) {
  const std::vector<eval::Subgoal> s =
      subgoals_along({{0.f, 0.f, 0.f}, {0.f, -4.f, 0.f}, {0.f, -4.f, 0.f}}, 2.f);
  ASSERT_EQ(s.size(), 2u);  // at s = 2, then the goal at s = 4
  EXPECT_FLOAT_EQ(s[0].path_s, 2.f);
  // The zero-length last segment keeps the heading of the one before it.
  EXPECT_FLOAT_EQ(s[1].yaw, -0.5f * std::numbers::pi_v<float>);
  EXPECT_EQ(subgoals_along({{1.f, 2.f, 3.f}}, 2.f).size(), 1u);
  EXPECT_TRUE(subgoals_along({}, 2.f).empty());
}

TEST(GeodesicRange, ScalesWithTheSceneAndIsClamped) {
  float lo = 0.f, hi = 0.f;
  geodesic_range({{0.f, 0.f, 0.f}, {30.f, 40.f, 3.f}}, &lo, &hi);
  EXPECT_FLOAT_EQ(lo, 10.f);
  EXPECT_FLOAT_EQ(hi, 37.5f);
  geodesic_range({{0.f, 0.f, 0.f}, {3.f, 4.f, 3.f}}, &lo, &hi);
  EXPECT_FLOAT_EQ(lo, 2.f);
  EXPECT_FLOAT_EQ(hi, 3.75f);
  geodesic_range({{0.f, 0.f, 0.f}, {300.f, 400.f, 3.f}}, &lo, &hi);
  EXPECT_FLOAT_EQ(lo, 40.f);
  EXPECT_FLOAT_EQ(hi, 40.f);
}

}  // namespace
}  // namespace skytopia::nav
