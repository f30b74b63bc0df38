// The difficulty measures on hand-made grids, where each answer can be worked out by hand, and
// the levels they sort episodes into.
#include "engine/nav/difficulty.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace skytopia::nav {
namespace {

// A 10 x 10 m grid of 0.1 m cells with 2 m clearance everywhere but a wall x in [4.9, 5.1] from
// y = 0 to y = wall_top (its cells at clearance 0, their neighbours at the distance to it).
OccupancyGrid walled(float wall_top) {
  const int n = 100;
  std::vector<float> clearance(n * n, 2.f);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float x = 0.1f * i, y = 0.1f * j;
      const float dx = std::max(0.f, std::abs(x - 5.f) - 0.1f);
      const float dy = std::max(0.f, y - wall_top);
      clearance[static_cast<size_t>(j) * n + i] = std::min(2.f, std::hypot(dx, dy));
    }
  return OccupancyGrid({0.f, 0.f}, 0.1f, n, n, std::move(clearance), 0.25f);
}

eval::Episode episode(const std::vector<Eigen::Vector3f>& path) {
  eval::Episode e;
  e.start_position = path.front();
  e.goal_position = path.back();
  e.reference_path = path;
  e.euclidean_distance = (path.back() - path.front()).head<2>().norm();
  for (size_t k = 1; k < path.size(); ++k) e.geodesic_distance += (path[k] - path[k - 1]).norm();
  return e;
}

TEST(Difficulty, TheStraightLineIsBlockedOnlyWhereTheWallStands) {
  const OccupancyGrid g = walled(6.f);
  EXPECT_TRUE(line_blocked(g, {2.f, 3.f}, {8.f, 3.f}));
  EXPECT_FALSE(line_blocked(g, {2.f, 8.f}, {8.f, 8.f}));   // passes above the wall's end
  EXPECT_FALSE(line_blocked(g, {2.f, 3.f}, {4.5f, 3.f}));  // stops short of it
  // Swept by the body: passing 0.02 m beyond the wall's end hits it, 0.2 m does not.
  EXPECT_TRUE(line_blocked(g, {2.f, 6.02f}, {8.f, 6.02f}));
  EXPECT_FALSE(line_blocked(g, {2.f, 6.2f}, {8.f, 6.2f}));
}

TEST(Difficulty, AngleOverLengthSumsTheTurns) {
  const float z = 1.4f;
  EXPECT_EQ(angle_over_length({{0, 0, z}, {3, 0, z}, {6, 0, z}}), 0.f);
  // One right angle over 4 m of path.
  EXPECT_NEAR(angle_over_length({{0, 0, z}, {2, 0, z}, {2, 2, z}}),
              0.5f * std::numbers::pi_v<float> / 4.f, 1e-6f);
  // Left then right: turns add up whatever their sign.
  EXPECT_NEAR(angle_over_length({{0, 0, z}, {1, 0, z}, {1, 1, z}, {2, 1, z}}),
              std::numbers::pi_v<float> / 3.f, 1e-6f);
  EXPECT_EQ(angle_over_length({{1, 1, z}}), 0.f);
}

TEST(Difficulty, AnEpisodeAroundTheWallMeasuresAsHard) {
  const OccupancyGrid g = walled(6.f);
  const float z = 1.4f;
  const eval::Episode e = episode({{2, 3, z}, {4.5f, 6.6f, z}, {5.5f, 6.6f, z}, {8, 3, z}});
  const Difficulty d = measure_difficulty(g, e);
  EXPECT_TRUE(d.line_blocked);
  EXPECT_NEAR(d.ratio, e.geodesic_distance / 6.f, 1e-5f);
  EXPECT_GT(d.ratio, kHardRatio);
  EXPECT_NEAR(d.min_clearance, 0.6f, 0.06f);  // where the path rounds the wall's end
  EXPECT_GT(d.angle_over_length, 0.f);
  EXPECT_TRUE(meets(d, DifficultyLevel::kAny));
  EXPECT_TRUE(meets(d, DifficultyLevel::kMedium));
  EXPECT_TRUE(meets(d, DifficultyLevel::kHard));
  EXPECT_FALSE(meets(d, DifficultyLevel::kEasy));

  const Difficulty open = measure_difficulty(g, episode({{2, 8, z}, {8, 8, z}}));
  EXPECT_FALSE(open.line_blocked);
  EXPECT_EQ(open.ratio, 1.f);
  EXPECT_TRUE(meets(open, DifficultyLevel::kEasy));
  EXPECT_FALSE(meets(open, DifficultyLevel::kMedium));
}

TEST(Difficulty, LevelsParseByNameAndTheSummaryAverages) {
  for (const char* name : {"easy", "medium", "hard", "any"}) {
    const auto l = parse_difficulty(name);
    ASSERT_TRUE(l) << name;
    EXPECT_STREQ(difficulty_name(*l), name);
  }
  EXPECT_FALSE(parse_difficulty("extreme"));
  EXPECT_FALSE(parse_difficulty(""));

  const OccupancyGrid g = walled(6.f);
  const float z = 1.4f;
  std::vector<eval::Episode> set = {
      episode({{2, 3, z}, {4.5f, 6.6f, z}, {5.5f, 6.6f, z}, {8, 3, z}}),
      episode({{2, 8, z}, {8, 8, z}})};
  for (eval::Episode& e : set) e.difficulty = measure_difficulty(g, e);
  set.push_back(episode({{1, 1, z}, {1, 2, z}}));  // from an older file: no measures
  const DifficultySummary s = summarize(set);
  EXPECT_EQ(s.episodes, 3u);
  EXPECT_EQ(s.measured, 2u);
  EXPECT_DOUBLE_EQ(s.line_blocked, 0.5);
  EXPECT_DOUBLE_EQ(s.near_straight, 0.5);
  EXPECT_NEAR(s.mean_ratio, 0.5 * (set[0].difficulty->ratio + 1.0), 1e-6);
  EXPECT_NE(describe(s).find("line blocked 50 %"), std::string::npos) << describe(s);
}

}  // namespace
}  // namespace skytopia::nav
