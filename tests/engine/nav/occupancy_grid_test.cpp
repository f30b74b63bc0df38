// The occupancy grid: built from an inline SDF of a box, it must block exactly where the box is
// within the inflation, agree with scene::navigable_area, and its segment test must match a
// brute-force check against every blocked cell.
#include "engine/nav/occupancy_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/core/rng.h"

namespace skytopia::nav {
namespace {

// Signed distance to an axis-aligned box, exact inside and out.
float box_distance(const Eigen::Vector3f& p, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  const Eigen::Vector3f c = 0.5f * (lo + hi), h = 0.5f * (hi - lo);
  const Eigen::Vector3f q = (p - c).cwiseAbs() - h;
  return q.cwiseMax(0.f).norm() + std::min(q.maxCoeff(), 0.f);
}

// A 4 × 3 × 2 m volume at 0.1 m voxels holding a tall box (x 1.6–2.4, y 1.2–1.8, z 0–2) and a low
// crate (x 0.4–0.8, y 0.4–0.8, z 0–0.3) that sits below the flight band.
const Eigen::Vector3f kBoxLo(1.6f, 1.2f, 0.f), kBoxHi(2.4f, 1.8f, 2.f);
const Eigen::Vector3f kCrateLo(0.4f, 0.4f, 0.f), kCrateHi(0.8f, 0.8f, 0.3f);

scene::Sdf room_sdf() {
  const float voxel = 0.1f;
  const Eigen::Vector3i dims(41, 31, 21);
  std::vector<float> values;
  for (int k = 0; k < dims.z(); ++k) {
    for (int j = 0; j < dims.y(); ++j) {
      for (int i = 0; i < dims.x(); ++i) {
        const Eigen::Vector3f p(voxel * static_cast<float>(i), voxel * static_cast<float>(j),
                                voxel * static_cast<float>(k));
        values.push_back(
            std::min(box_distance(p, kBoxLo, kBoxHi), box_distance(p, kCrateLo, kCrateHi)));
      }
    }
  }
  return scene::Sdf(Eigen::Vector3f::Zero(), voxel, dims, std::move(values));
}

const scene::Aabb kRoom{{0.f, 0.f, 0.f}, {4.f, 3.f, 2.f}};

TEST(OccupancyGrid, BlocksTheBoxWithinTheInflationAndIgnoresWhatIsBelowTheBand) {
  const scene::Sdf sdf = room_sdf();
  const OccupancyGrid grid = OccupancyGrid::from_sdf(sdf, kRoom, 0.8f, 1.6f, 0.25f);
  EXPECT_EQ(grid.nx(), 41);
  EXPECT_EQ(grid.ny(), 31);
  EXPECT_FLOAT_EQ(grid.cell(), 0.1f);
  EXPECT_FLOAT_EQ(grid.inflation(), 0.25f);
  EXPECT_FALSE(grid.free_at({2.f, 1.5f}));   // inside the box
  EXPECT_FALSE(grid.free_at({2.6f, 1.5f}));  // 0.2 m from its face, inside the inflation
  EXPECT_TRUE(grid.free_at({2.7f, 1.5f}));   // 0.3 m from its face
  EXPECT_TRUE(grid.free_at({0.6f, 0.6f}));   // over the crate: 0.5 m below the band
  EXPECT_TRUE(grid.free_at({3.5f, 0.5f}));
  // Clearance is the distance to the box, the crate being farther in the band.
  EXPECT_NEAR(grid.clearance_at({3.5f, 1.5f}), 1.1f, 1e-5f);
  EXPECT_NEAR(grid.clearance_at({0.6f, 0.6f}), 0.5f, 1e-5f);
  EXPECT_LT(grid.clearance_at({2.f, 1.5f}), 0.f);
  EXPECT_EQ(grid.clearance_at({-5.f, 1.f}), 0.f);
  EXPECT_FALSE(grid.free_at({-5.f, 1.f}));
  EXPECT_FALSE(grid.free_at({1.f, 1e9f}));
  EXPECT_FALSE(grid.free_at({std::nanf(""), 1.f}));

  // A band reaching down to the crate sees it.
  const OccupancyGrid low = OccupancyGrid::from_sdf(sdf, kRoom, 0.2f, 1.6f, 0.25f);
  EXPECT_FALSE(low.free_at({0.6f, 0.6f}));
}

TEST(OccupancyGrid, FreeAreaEqualsTheScenesNavigableArea) {
  const scene::Sdf sdf = room_sdf();
  const scene::Aabb offset{{0.37f, 0.05f, 0.f}, {3.52f, 2.91f, 2.f}};
  const scene::Aabb wider{{-1.f, -1.f, 0.f}, {9.f, 9.f, 2.f}};
  for (const scene::Aabb& bounds : {kRoom, offset, wider}) {
    for (const float inflation : {0.f, 0.1f, 0.25f, 0.5f, 1.f}) {
      // The last band holds no node, which leaves nothing navigable.
      const std::pair<float, float> bands[] = {
          {0.8f, 1.6f}, {0.f, 2.f}, {0.25f, 0.35f}, {0.82f, 0.88f}};
      for (const auto& [z0, z1] : bands) {
        const OccupancyGrid grid = OccupancyGrid::from_sdf(sdf, bounds, z0, z1, inflation);
        const double area = scene::navigable_area(sdf, bounds, z0, z1, inflation);
        const double cell = grid.cell();
        EXPECT_DOUBLE_EQ(static_cast<double>(grid.free_cells()) * cell * cell, area)
            << "inflation " << inflation << " band " << z0 << "-" << z1;
      }
    }
  }
  // Some of those cases are neither all free nor all blocked, so the equality says something.
  const OccupancyGrid grid = OccupancyGrid::from_sdf(sdf, kRoom, 0.8f, 1.6f, 0.25f);
  EXPECT_GT(grid.free_cells(), 800u);
  EXPECT_LT(grid.free_cells(), 41u * 31u - 50u);
}

TEST(OccupancyGrid, CellsSitOnTheSdfNodesInsideTheBounds) {
  const scene::Sdf sdf = room_sdf();
  const scene::Aabb bounds{{0.37f, 0.05f, 0.f}, {3.52f, 2.91f, 2.f}};
  const OccupancyGrid grid = OccupancyGrid::from_sdf(sdf, bounds, 0.75f, 1.65f, 0.25f);
  // Nodes 4..35 in x (0.4–3.5 m), 1..29 in y (0.1–2.9 m) and 8..16 in z (0.8–1.6 m).
  EXPECT_EQ(grid.nx(), 32);
  EXPECT_EQ(grid.ny(), 29);
  EXPECT_TRUE(grid.origin().isApprox(sdf.node(4, 1, 0).head<2>()));
  for (int j = 0; j < grid.ny(); ++j) {
    for (int i = 0; i < grid.nx(); ++i) {
      float c = sdf.at(i + 4, j + 1, 8);
      for (int k = 9; k <= 16; ++k) c = std::min(c, sdf.at(i + 4, j + 1, k));
      ASSERT_EQ(grid.clearance(i, j), c);
      ASSERT_EQ(grid.free(i, j), c >= 0.25f);
    }
  }
}

TEST(OccupancyGrid, CellOfInvertsCentre) {
  const OccupancyGrid grid({-3.f, 2.f}, 0.25f, 17, 9, std::vector<float>(17 * 9, 1.f), 0.2f);
  core::Rng rng(3);
  for (int j = 0; j < grid.ny(); ++j) {
    for (int i = 0; i < grid.nx(); ++i) {
      const Eigen::Vector2f c = grid.centre(i, j);
      EXPECT_EQ(grid.cell_of(c), Eigen::Vector2i(i, j));
      const Eigen::Vector2f jitter(rng.uniform(-0.49f, 0.49f), rng.uniform(-0.49f, 0.49f));
      EXPECT_EQ(grid.cell_of(c + grid.cell() * jitter), Eigen::Vector2i(i, j));
    }
  }
  EXPECT_FALSE(grid.inside(grid.cell_of({-100.f, 2.f}).x(), 0));
  EXPECT_FALSE(grid.inside(0, grid.cell_of({-3.f, 1e30f}).y()));
}

TEST(OccupancyGrid, SegmentsThroughTheBoxAreBlockedAndAroundItFree) {
  const OccupancyGrid grid = OccupancyGrid::from_sdf(room_sdf(), kRoom, 0.8f, 1.6f, 0.25f);
  EXPECT_FALSE(grid.segment_free({0.5f, 1.5f}, {3.5f, 1.5f}));  // straight through
  EXPECT_TRUE(grid.segment_free({0.5f, 0.5f}, {3.5f, 0.5f}));   // beside it
  EXPECT_TRUE(grid.segment_free({0.5f, 2.6f}, {3.5f, 2.6f}));
  EXPECT_TRUE(grid.segment_free({1.2f, 0.3f}, {1.2f, 2.7f}));   // past its left face
  EXPECT_FALSE(grid.segment_free({1.2f, 0.3f}, {2.9f, 2.7f}));  // diagonally through it
  EXPECT_TRUE(grid.segment_free({1.f, 1.f}, {1.f, 1.f}));
  EXPECT_FALSE(grid.segment_free({2.f, 1.5f}, {2.f, 1.5f}));   // a point inside
  EXPECT_FALSE(grid.segment_free({3.5f, 1.5f}, {5.f, 1.5f}));  // leaves the grid
  EXPECT_FALSE(grid.segment_free({3.5f, 1.5f}, {3.5f, std::nanf("")}));
}

TEST(OccupancyGrid, SegmentThroughACornerTouchesBothSideCells) {
  // . #
  // # .   cells (1, 0) and (0, 1) blocked: the diagonal between the free ones touches both.
  const OccupancyGrid grid({0.f, 0.f}, 1.f, 2, 2, {1.f, 0.f, 0.f, 1.f}, 0.5f);
  EXPECT_FALSE(grid.segment_free({0.f, 0.f}, {1.f, 1.f}));
  const OccupancyGrid one_side({0.f, 0.f}, 1.f, 2, 2, {1.f, 0.f, 1.f, 1.f}, 0.5f);
  EXPECT_FALSE(one_side.segment_free({0.f, 0.f}, {1.f, 1.f}));
  const OccupancyGrid open({0.f, 0.f}, 1.f, 2, 2, {1.f, 1.f, 1.f, 1.f}, 0.5f);
  EXPECT_TRUE(open.segment_free({0.f, 0.f}, {1.f, 1.f}));
}

// Brute force: the segment meets the closed square [lo, hi] (slab clipping).
bool segment_meets_box(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                       const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  double t0 = 0.0, t1 = 1.0;
  for (int axis = 0; axis < 2; ++axis) {
    const double d = b[axis] - a[axis];
    if (d == 0.0) {
      if (a[axis] < lo[axis] || a[axis] > hi[axis]) return false;
      continue;
    }
    double u0 = (lo[axis] - a[axis]) / d, u1 = (hi[axis] - a[axis]) / d;
    if (u0 > u1) std::swap(u0, u1);
    t0 = std::max(t0, u0);
    t1 = std::min(t1, u1);
    if (t0 > t1) return false;
  }
  return true;
}

TEST(OccupancyGrid, SegmentFreeMatchesABruteForceCheckOfEveryCell) {
  core::Rng rng(11);
  int blocked_segments = 0, free_segments = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int nx = rng.integer(3, 25), ny = rng.integer(3, 25);
    const float cell = rng.uniform(0.05f, 1.f);
    const Eigen::Vector2f origin(rng.uniform(-5.f, 5.f), rng.uniform(-5.f, 5.f));
    const double density = rng.uniform(0.f, 0.3f);
    std::vector<float> clearance(static_cast<size_t>(nx * ny));
    for (float& c : clearance) c = rng.chance(density) ? 0.f : 1.f;
    const OccupancyGrid grid(origin, cell, nx, ny, clearance, 0.5f);
    const auto random_point = [&] {
      return Eigen::Vector2f(
          origin.x() + cell * rng.uniform(-0.45f, static_cast<float>(nx) - 0.55f),
          origin.y() + cell * rng.uniform(-0.45f, static_cast<float>(ny) - 0.55f));
    };
    for (int s = 0; s < 50; ++s) {
      const Eigen::Vector2f a = random_point();
      const Eigen::Vector2f b = rng.chance(0.1) ? a : random_point();
      bool expected = true;
      for (int j = 0; j < ny && expected; ++j) {
        for (int i = 0; i < nx && expected; ++i) {
          if (grid.free(i, j)) continue;
          const Eigen::Vector2d c = grid.centre(i, j).cast<double>();
          const Eigen::Vector2d h = Eigen::Vector2d::Constant(0.5 * cell);
          expected = !segment_meets_box(a.cast<double>(), b.cast<double>(), c - h, c + h);
        }
      }
      ASSERT_EQ(grid.segment_free(a, b), expected)
          << "trial " << trial << " a " << a.transpose() << " b " << b.transpose();
      (expected ? free_segments : blocked_segments) += 1;
    }
  }
  EXPECT_GT(blocked_segments, 300);
  EXPECT_GT(free_segments, 300);
}

}  // namespace
}  // namespace skytopia::nav
