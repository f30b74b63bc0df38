// One episode between two points, on a hand-made grid where the answers can be worked out: the
// reference path, its length, the subgoals, and a random start that reaches the goal.
#include "engine/nav/episode_plan.h"

#include <gtest/gtest.h>

#include <cmath>

namespace skytopia::nav {
namespace {

// A 10 x 10 m grid of 0.1 m cells, 2 m of clearance everywhere but a wall x in [4.9, 5.1] from
// y = 0 to y = 6 (its cells at clearance 0, their neighbours at the distance to it).
OccupancyGrid walled() {
  const int n = 100;
  std::vector<float> clearance(n * n, 2.f);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float dx = std::max(0.f, std::abs(0.1f * i - 5.f) - 0.1f);
      const float dy = std::max(0.f, 0.1f * j - 6.f);
      clearance[static_cast<size_t>(j) * n + i] = std::min(2.f, std::hypot(dx, dy));
    }
  return OccupancyGrid({0.f, 0.f}, 0.1f, n, n, std::move(clearance), 0.25f);
}

scene::SceneSpec spec() {
  scene::SceneSpec s;
  s.id = "walled";
  s.flight_z_min = 1.f;
  s.flight_z_max = 2.f;
  return s;
}

TEST(EpisodePlan, AStraightEpisodeHasItsSubgoalsEveryTwoMetres) {
  const OccupancyGrid g = walled();
  const std::optional<eval::Episode> e = plan_episode(spec(), g, {1.f, 8.f}, {8.f, 8.f}, 0.3f);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->scene_id, "walled");
  EXPECT_EQ(e->start_position, Eigen::Vector3f(1.f, 8.f, 1.5f));
  EXPECT_EQ(e->goal_position, Eigen::Vector3f(8.f, 8.f, 1.5f));
  EXPECT_FLOAT_EQ(e->start_yaw, 0.3f);
  EXPECT_NEAR(e->geodesic_distance, 7.f, 1e-4);
  EXPECT_NEAR(e->euclidean_distance, 7.f, 1e-4);
  ASSERT_EQ(e->subgoals.size(), 4u);  // at 2, 4 and 6 m, and at the goal
  for (size_t k = 0; k + 1 < e->subgoals.size(); ++k) {
    EXPECT_NEAR(e->subgoals[k].path_s, 2.f * (k + 1), 1e-4);
    EXPECT_NEAR(e->subgoals[k].position.x(), 1.f + 2.f * (k + 1), 1e-4);
    EXPECT_NEAR(e->subgoals[k].yaw, 0.f, 1e-6);
  }
  EXPECT_EQ(e->subgoals.back().position, e->goal_position);
  EXPECT_EQ(e->goal_yaw, e->subgoals.back().yaw);
  EXPECT_FALSE(e->difficulty);  // left for the sampler to measure
}

TEST(EpisodePlan, AWallMakesTheReferencePathGoRoundIt) {
  const OccupancyGrid g = walled();
  const std::optional<eval::Episode> e = plan_episode(spec(), g, {2.f, 2.f}, {8.f, 2.f}, 0.f);
  ASSERT_TRUE(e);
  float top = 0.f;
  for (const Eigen::Vector3f& p : e->reference_path) top = std::max(top, p.y());
  EXPECT_GT(top, 6.f);  // over the wall's end
  EXPECT_GT(e->geodesic_distance, e->euclidean_distance + 4.f);
  float length = 0.f;
  for (size_t k = 1; k < e->reference_path.size(); ++k)
    length += (e->reference_path[k] - e->reference_path[k - 1]).norm();
  EXPECT_NEAR(e->geodesic_distance, length, 1e-3);
}

TEST(EpisodePlan, AGoalInsideTheWallHasNoEpisode) {
  EXPECT_FALSE(plan_episode(spec(), walled(), {2.f, 2.f}, {5.f, 2.f}, 0.f));
}

TEST(EpisodePlan, ARandomStartIsFreeRoomyReachableAndSeeded) {
  const OccupancyGrid g = walled();
  const std::optional<Eigen::Vector2f> a = random_start(g, {8.f, 2.f}, 7);
  ASSERT_TRUE(a);
  EXPECT_EQ(*a, *random_start(g, {8.f, 2.f}, 7));
  EXPECT_TRUE(g.free_at(*a));
  const Eigen::Vector2i c = g.cell_of(*a);
  EXPECT_GE(g.clearance(c.x(), c.y()), kStartClearance);
  EXPECT_TRUE(plan_path(g, *a, {8.f, 2.f}));
  // No cell has 3 m of room, so no start is found.
  EXPECT_FALSE(random_start(g, {8.f, 2.f}, 7, 3.f, 50));
}

}  // namespace
}  // namespace skytopia::nav
