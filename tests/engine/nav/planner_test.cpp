// A* against its Dijkstra reference on many random grids, hand-made cases with known answers, and
// the string-pulling smoother.
#include "engine/nav/planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/core/rng.h"

namespace skytopia::nav {
namespace {

constexpr float kSqrt2 = 1.41421356f;

// A grid drawn as text, top row first: '#' blocked, anything else free. Cells are 0.5 m.
OccupancyGrid grid_from(const std::vector<std::string>& rows, float cell = 0.5f) {
  const int ny = static_cast<int>(rows.size()), nx = static_cast<int>(rows[0].size());
  std::vector<float> clearance(static_cast<size_t>(nx * ny));
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      clearance[static_cast<size_t>(j * nx + i)] = rows[ny - 1 - j][i] == '#' ? 0.f : 1.f;
    }
  }
  return OccupancyGrid({0.f, 0.f}, cell, nx, ny, std::move(clearance), 0.5f);
}

OccupancyGrid random_grid(core::Rng* rng) {
  const int nx = rng->integer(5, 30), ny = rng->integer(5, 30);
  const double density = rng->uniform(0.f, 0.4f);
  std::vector<float> clearance(static_cast<size_t>(nx * ny));
  for (float& c : clearance) c = rng->chance(density) ? 0.f : 1.f;
  return OccupancyGrid({rng->uniform(-3.f, 3.f), rng->uniform(-3.f, 3.f)}, rng->uniform(0.1f, 1.f),
                       nx, ny, std::move(clearance), 0.5f);
}

// Adjacent moves between free cells, diagonals only with both side cells free.
::testing::AssertionResult valid_path(const OccupancyGrid& grid,
                                      const std::vector<Eigen::Vector2i>& cells,
                                      const Eigen::Vector2i& start, const Eigen::Vector2i& goal) {
  if (cells.empty() || cells.front() != start || cells.back() != goal) {
    return ::testing::AssertionFailure() << "does not run from start to goal";
  }
  for (size_t k = 0; k < cells.size(); ++k) {
    const Eigen::Vector2i& c = cells[k];
    if (!grid.free(c.x(), c.y())) return ::testing::AssertionFailure() << "blocked cell " << k;
    if (k == 0) continue;
    const Eigen::Vector2i d = c - cells[k - 1];
    if (d.cwiseAbs().maxCoeff() != 1) return ::testing::AssertionFailure() << "jump at " << k;
    if (d.x() != 0 && d.y() != 0 &&
        (!grid.free(cells[k - 1].x() + d.x(), cells[k - 1].y()) ||
         !grid.free(cells[k - 1].x(), cells[k - 1].y() + d.y()))) {
      return ::testing::AssertionFailure() << "cuts a corner at " << k;
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(Planner, AStarMatchesDijkstraOnRandomGrids) {
  core::Rng rng(2024);
  int found = 0, unreachable = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const OccupancyGrid grid = random_grid(&rng);
    for (int pair = 0; pair < 5; ++pair) {
      const Eigen::Vector2i s(rng.integer(0, grid.nx() - 1), rng.integer(0, grid.ny() - 1));
      const Eigen::Vector2i g(rng.integer(0, grid.nx() - 1), rng.integer(0, grid.ny() - 1));
      const auto a = astar(grid, s, g);
      const auto d = dijkstra(grid, s, g);
      ASSERT_EQ(a.has_value(), d.has_value()) << "trial " << trial;
      const DistanceField field = distance_field(grid, s);
      if (!a) {
        EXPECT_TRUE(!grid.free(s.x(), s.y()) || !grid.free(g.x(), g.y()) ||
                    std::isinf(field.at(g.x(), g.y())));
        ++unreachable;
        continue;
      }
      ++found;
      ASSERT_TRUE(valid_path(grid, *a, s, g)) << "A*, trial " << trial;
      ASSERT_TRUE(valid_path(grid, *d, s, g)) << "Dijkstra, trial " << trial;
      const float cost = cell_path_cost(grid, *a);
      EXPECT_NEAR(cost, cell_path_cost(grid, *d), 1e-4f) << "trial " << trial;
      EXPECT_NEAR(cost, field.at(g.x(), g.y()), 1e-4f) << "trial " << trial;
      EXPECT_EQ(*astar(grid, s, g), *a) << "A* is not deterministic";
    }
  }
  // The draw covers both outcomes plentifully.
  EXPECT_GT(found, 300);
  EXPECT_GT(unreachable, 100);
}

TEST(Planner, ConnectedRegionsAgreeWithAStar) {
  core::Rng rng(99);
  int same = 0, apart = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const OccupancyGrid grid = random_grid(&rng);
    const std::vector<int32_t> region = connected_regions(grid);
    ASSERT_EQ(region.size(), static_cast<size_t>(grid.nx()) * grid.ny());
    for (int pair = 0; pair < 10; ++pair) {
      const Eigen::Vector2i s(rng.integer(0, grid.nx() - 1), rng.integer(0, grid.ny() - 1));
      const Eigen::Vector2i g(rng.integer(0, grid.nx() - 1), rng.integer(0, grid.ny() - 1));
      const int32_t rs = region[grid.index(s.x(), s.y())], rg = region[grid.index(g.x(), g.y())];
      EXPECT_EQ(rs < 0, !grid.free(s.x(), s.y()));
      const bool joined = rs >= 0 && rs == rg;
      ASSERT_EQ(joined, astar(grid, s, g).has_value()) << "trial " << trial;
      ++(joined ? same : apart);
    }
  }
  EXPECT_GT(same, 100);
  EXPECT_GT(apart, 100);
}

TEST(Planner, StraightCorridorCostsItsLength) {
  const OccupancyGrid grid = grid_from({
      "##########",
      "..........",
      "##########",
  });
  const auto path = astar(grid, {0, 1}, {9, 1});
  ASSERT_TRUE(path);
  EXPECT_EQ(path->size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_EQ((*path)[i], Eigen::Vector2i(i, 1));
  EXPECT_FLOAT_EQ(cell_path_cost(grid, *path), 4.5f);
  EXPECT_FLOAT_EQ(distance_field(grid, {0, 1}).at(9, 1), 4.5f);
}

TEST(Planner, WallWithAGapMakesADetour) {
  // The wall at x = 5 leaves one gap, at the top (5, 10).
  const OccupancyGrid grid = grid_from({
      "...........",
      ".....#.....",
      ".....#.....",
      ".....#.....",
      ".....#.....",
      ".....#.....",
      ".....#.....",
      ".....#.....",
      ".....#.....",
      ".....#.....",
      ".....#.....",
  });
  const auto path = astar(grid, {1, 1}, {9, 1});
  ASSERT_TRUE(path);
  EXPECT_TRUE(valid_path(grid, *path, {1, 1}, {9, 1}));
  EXPECT_NE(std::find(path->begin(), path->end(), Eigen::Vector2i(5, 10)), path->end());
  // (1, 1) to (4, 10): 3 diagonal + 6 straight; across the gap, 2 straight (the wall's side cells
  // forbid diagonals into it); (6, 10) to (9, 1): 3 diagonal + 6 straight.
  EXPECT_NEAR(cell_path_cost(grid, *path), 0.5f * (6.f * kSqrt2 + 14.f), 1e-5f);
}

TEST(Planner, UnreachableOrBlockedEndsGiveNoPath) {
  const OccupancyGrid grid = grid_from({
      "...#...",
      "...#...",
      "...#...",
  });
  EXPECT_FALSE(astar(grid, {0, 0}, {6, 2}));
  EXPECT_FALSE(dijkstra(grid, {0, 0}, {6, 2}));
  EXPECT_TRUE(std::isinf(distance_field(grid, {0, 0}).at(6, 2)));
  EXPECT_FALSE(astar(grid, {3, 1}, {0, 0}));   // blocked start
  EXPECT_FALSE(astar(grid, {0, 0}, {3, 1}));   // blocked goal
  EXPECT_FALSE(astar(grid, {-1, 0}, {0, 0}));  // outside
  EXPECT_FALSE(plan_path(grid, {0.f, 0.f}, {3.f, 1.f}));
  EXPECT_TRUE(std::isinf(distance_field(grid, {3, 1}).at(0, 0)));
  const auto same = astar(grid, {1, 1}, {1, 1});
  ASSERT_TRUE(same);
  EXPECT_EQ(same->size(), 1u);
}

TEST(Planner, DiagonalMovesNeverCutACorner) {
  // Only a diagonal joins the two free cells, and it squeezes between blocked ones.
  EXPECT_FALSE(astar(grid_from({"#.", ".#"}), {0, 0}, {1, 1}));
  // With one side cell open, the path goes around through it.
  const OccupancyGrid one_side = grid_from({"..", ".#"});
  const auto path = astar(one_side, {0, 0}, {1, 1});
  ASSERT_TRUE(path);
  EXPECT_EQ(path->size(), 3u);
  EXPECT_FLOAT_EQ(cell_path_cost(one_side, *path), 1.f);
}

TEST(Planner, SmoothedPathsAreShorterAndStayInFreeSpace) {
  core::Rng rng(77);
  int multi_vertex = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const OccupancyGrid grid = random_grid(&rng);
    const Eigen::Vector2i s(rng.integer(0, grid.nx() - 1), rng.integer(0, grid.ny() - 1));
    const Eigen::Vector2i g(rng.integer(0, grid.nx() - 1), rng.integer(0, grid.ny() - 1));
    const auto cells = astar(grid, s, g);
    if (!cells) continue;
    const Eigen::Vector2f a = grid.centre(s.x(), s.y()), b = grid.centre(g.x(), g.y());
    const Path path = smooth_path(grid, *cells, a, b);
    ASSERT_GE(path.points.size(), 2u);
    EXPECT_EQ(path.points.front(), a);
    EXPECT_EQ(path.points.back(), b);
    EXPECT_LE(path.length, cell_path_cost(grid, *cells) + 1e-4f) << "trial " << trial;
    EXPECT_GE(path.length, (b - a).norm() - 1e-4f);
    EXPECT_FLOAT_EQ(path.length, polyline_length(path.points));
    for (size_t k = 1; k < path.points.size(); ++k) {
      EXPECT_TRUE(grid.segment_free(path.points[k - 1], path.points[k]))
          << "trial " << trial << " segment " << k;
    }
    multi_vertex += path.points.size() > 2 ? 1 : 0;
  }
  EXPECT_GT(multi_vertex, 30);
}

TEST(Planner, PathAroundAnLShapedObstacleBendsAtItsCorner) {
  // The free space is an L: a strip along the bottom and one up the right side.
  const OccupancyGrid grid = grid_from({
      "######....",
      "######....",
      "######....",
      "######....",
      "######....",
      "######....",
      "######....",  // y = 3: the obstacle's bottom-right cell is (5, 3)
      "..........",
      "..........",
      "..........",
  });
  const std::optional<Path> path = plan_path(grid, grid.centre(0, 1), grid.centre(7, 9));
  ASSERT_TRUE(path);
  // The taut string bends at the free cell diagonally below-right of the obstacle's corner.
  ASSERT_EQ(path->points.size(), 3u);
  EXPECT_EQ(path->points[1], grid.centre(6, 2));
  const float expected = (grid.centre(6, 2) - grid.centre(0, 1)).norm() +
                         (grid.centre(7, 9) - grid.centre(6, 2)).norm();
  EXPECT_NEAR(path->length, expected, 1e-5f);
}

TEST(Planner, UnobstructedPathIsOneSegmentBetweenTheExactEnds) {
  const OccupancyGrid grid = grid_from(std::vector<std::string>(12, std::string(15, '.')));
  const Eigen::Vector2f a(0.61f, 0.3f), b(6.2f, 4.9f);  // not at cell centres
  const std::optional<Path> path = plan_path(grid, a, b);
  ASSERT_TRUE(path);
  ASSERT_EQ(path->points.size(), 2u);
  EXPECT_EQ(path->points[0], a);
  EXPECT_EQ(path->points[1], b);
  EXPECT_FLOAT_EQ(path->length, (b - a).norm());
  // The cell path it came from zigzags on the grid and is longer.
  EXPECT_GT(cell_path_cost(grid, *astar(grid, grid.cell_of(a), grid.cell_of(b))), path->length);
}

TEST(Planner, PolylineLength) {
  EXPECT_EQ(polyline_length({}), 0.f);
  EXPECT_EQ(polyline_length({{1.f, 2.f}}), 0.f);
  EXPECT_FLOAT_EQ(polyline_length({{0.f, 0.f}, {3.f, 4.f}, {3.f, 0.f}}), 9.f);
}

TEST(Planner, NearestFreeIsTheClosestFreeCellWithinReach) {
  const OccupancyGrid grid = grid_from({
      "#####",
      "###..",
      "#####",
  });
  // From the blocked cell (1, 1), the free (3, 1) is 1 m away: out of a 0.5 m reach.
  EXPECT_FALSE(nearest_free(grid, {0.5f, 0.5f}, 0.5f));
  const std::optional<Eigen::Vector2f> out = nearest_free(grid, {0.6f, 0.5f}, 1.f);
  ASSERT_TRUE(out);
  EXPECT_TRUE(out->isApprox(Eigen::Vector2f(1.5f, 0.5f)));
  // A free point is its own answer.
  EXPECT_TRUE(nearest_free(grid, {1.9f, 0.4f}, 1.f)->isApprox(Eigen::Vector2f(1.9f, 0.4f)));
}

}  // namespace
}  // namespace skytopia::nav
