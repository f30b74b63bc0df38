// The flight map: where a view's points and rays land, how stray points fade when seen through,
// the cells known free, and the planning grid that is optimistic about what was never seen.
#include "engine/nav/flight_map.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/nav/planner.h"

namespace skytopia::nav {
namespace {

constexpr float kHalfFov = 0.72f;

// A wall across the view `distance` ahead, as obstacle points every 5 cm.
std::vector<Eigen::Vector2f> wall_ahead(float distance, float half_width) {
  std::vector<Eigen::Vector2f> points;
  for (float y = -half_width; y <= half_width; y += 0.05f) points.push_back({distance, y});
  return points;
}

bool occupied_at(const FlightMap& map, const Eigen::Vector2f& p) {
  const Eigen::Vector2i c = map.cell_of(p);
  return map.occupied(c.x(), c.y());
}

int score_at(const FlightMap& map, const Eigen::Vector2f& p) {
  const Eigen::Vector2i c = map.cell_of(p);
  return map.score(c.x(), c.y());
}

TEST(FlightMap, AViewMarksItsPointsAndClearsTheCellsBeforeThem) {
  FlightMap map({0, 0}, 5.f);
  EXPECT_EQ(map.nx(), 51);
  EXPECT_EQ(map.occupied_cells(), 0u);
  map.add_view(wall_ahead(2.f, 0.5f), {0, 0}, 0.f, kHalfFov);
  EXPECT_TRUE(occupied_at(map, {2.f, 0.f}));
  EXPECT_TRUE(occupied_at(map, {2.f, 0.4f}));
  EXPECT_LT(score_at(map, {1.f, 0.f}), 0);   // seen through
  EXPECT_EQ(score_at(map, {-2.f, 0.f}), 0);  // behind: never seen
  EXPECT_EQ(score_at(map, {1.f, 1.5f}), 0);  // outside the field of view
  // With no point in a bearing, its ray clears up to the carve range and no farther.
  EXPECT_LT(score_at(map, {2.f, 1.2f}), 0);
  EXPECT_EQ(score_at(map, {3.5f, 2.f}), 0);

  // The same wall seen from (1, 1), turned a quarter left, lies along y = 3 in the map.
  FlightMap turned({0, 0}, 5.f);
  turned.add_view(wall_ahead(2.f, 0.5f), {1, 1}, static_cast<float>(M_PI) / 2, kHalfFov);
  EXPECT_TRUE(occupied_at(turned, {1.f, 3.f}));
  EXPECT_TRUE(occupied_at(turned, {0.6f, 3.f}));
  EXPECT_FALSE(occupied_at(turned, {3.f, 1.f}));
  EXPECT_LT(score_at(turned, {1.f, 2.f}), 0);
}

TEST(FlightMap, AStrayPointFadesWhenItIsSeenThroughOftenEnough) {
  FlightMap map({0, 0}, 5.f);
  map.add_view({{1.5f, 0.f}}, {0, 0}, 0.f, kHalfFov);
  ASSERT_TRUE(occupied_at(map, {1.5f, 0.f}));
  const FlightMapOptions o;
  for (int i = 0; i < o.hit / o.miss; ++i)
    map.add_view(wall_ahead(2.5f, 0.3f), {0, 0}, 0.f, kHalfFov);
  EXPECT_FALSE(occupied_at(map, {1.5f, 0.f}));
  EXPECT_TRUE(occupied_at(map, {2.5f, 0.f}));
}

TEST(FlightMap, ClearedCellsAreKnownFreeAndAForgottenMapIsUnseen) {
  FlightMap map({0, 0}, 5.f);
  map.add_view(wall_ahead(2.f, 0.5f), {0, 0}, 0.f, kHalfFov);
  map.clear({2.f, 0.f}, 0.25f);
  EXPECT_FALSE(occupied_at(map, {2.f, 0.f}));
  EXPECT_EQ(score_at(map, {2.f, 0.2f}), FlightMapOptions{}.min_score);
  EXPECT_TRUE(occupied_at(map, {2.f, 0.4f}));
  map.clear({50.f, 0.f}, 1.f);  // outside the map: nothing to clear
  map.forget();
  EXPECT_EQ(map.occupied_cells(), 0u);
  EXPECT_EQ(score_at(map, {2.f, 0.2f}), 0);
}

TEST(FlightMap, ItsGridKeepsClearOfSeenSurfacesAndPlansAroundThem) {
  FlightMap map({0, 0}, 5.f);
  map.add_view(wall_ahead(2.f, 1.f), {0, 0}, 0.f, kHalfFov);
  const OccupancyGrid grid = map.grid(0.3f);
  EXPECT_FALSE(grid.free_at({2.f, 0.f}));
  EXPECT_FALSE(grid.free_at({1.8f, 0.f}));
  // Five cells from the wall's cells: 4.5 cells to their edge.
  EXPECT_NEAR(grid.clearance_at({1.f, 0.f}), 0.9f, 1e-5f);
  EXPECT_TRUE(grid.free_at({-3.f, 0.f}));  // never seen, so free
  EXPECT_TRUE(grid.free_at({4.f, 0.f}));   // behind the wall, unseen
  const std::optional<Path> path = plan_path(grid, {0, 0}, {4, 0});
  ASSERT_TRUE(path);
  EXPECT_GT(path->length, 2 * std::hypot(2.f, 1.3f));
  for (size_t i = 1; i < path->points.size(); ++i)
    EXPECT_TRUE(grid.segment_free(path->points[i - 1], path->points[i]));
  // An empty map is free everywhere inside it, and nowhere outside.
  const OccupancyGrid empty = FlightMap({0, 0}, 5.f).grid(0.3f);
  EXPECT_EQ(empty.free_cells(), static_cast<size_t>(empty.nx()) * empty.ny());
  EXPECT_FALSE(empty.free_at({6.f, 0.f}));
}

}  // namespace
}  // namespace skytopia::nav
