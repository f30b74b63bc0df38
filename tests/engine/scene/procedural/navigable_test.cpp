#include "engine/scene/procedural/navigable.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "engine/scene/procedural/mesh_builder.h"

namespace skytopia::scene::procedural {
namespace {

const Aabb kBox{{0, 0, 0}, {10, 6, 3}};

TEST(Navigable, EmptyVolumeIsAllFree) {
  MeshBuilder b;
  b.add_box({0, 0, -0.2f}, {10, 6, 0}, 0);  // the floor is under the band
  const NavigableRaster r = navigable_raster(b.mesh(), kBox, 0.8f, 2.f);
  EXPECT_EQ(r.nx, 100);
  EXPECT_EQ(r.ny, 60);
  EXPECT_NEAR(r.area_m2(), 60.0, 1e-4);
  EXPECT_TRUE(r.free_at({5, 3}));
  EXPECT_FALSE(r.free_at({-1, 3}));
  EXPECT_FALSE(r.free_at({5, 7}));
}

TEST(Navigable, ObstacleFootprintIsInflated) {
  MeshBuilder b;
  b.add_box({2, 2, 0}, {4, 3, 1.5f}, 0);  // 2 x 1 m, reaches into the band
  const NavigableRaster r = navigable_raster(b.mesh(), kBox, 0.8f, 2.f);
  // Inflating a 2 x 1 rectangle by 0.1 m gives 2.2 x 1.2 less the four rounded corners.
  const double blocked = 2.2 * 1.2 - (0.04 - 3.14159 * 0.01);
  EXPECT_NEAR(r.area_m2(), 60.0 - blocked, 0.15);
  EXPECT_FALSE(r.free_at({3, 2.5f}));
  EXPECT_FALSE(r.free_at({1.95f, 2.5f}));
  EXPECT_TRUE(r.free_at({1.85f, 2.5f}));
}

TEST(Navigable, ThingsOutsideTheBandDoNotBlock) {
  MeshBuilder b;
  b.add_box({2, 2, 0}, {4, 3, 0.7f}, 0);           // a table under the band
  b.add_box({6, 2, 2.1f}, {8, 4, 3}, 0);           // a lamp above it
  b.add_prism({5, 5, 0}, {5, 5, 3}, 0.2f, 12, 0);  // a pillar through it
  const NavigableRaster r = navigable_raster(b.mesh(), kBox, 0.8f, 2.f);
  EXPECT_TRUE(r.free_at({3, 2.5f}));
  EXPECT_TRUE(r.free_at({7, 3}));
  EXPECT_FALSE(r.free_at({5, 5}));
  EXPECT_FALSE(r.free_at({5.25f, 5}));
  EXPECT_TRUE(r.free_at({5.35f, 5}));
}

TEST(Navigable, WallsAroundTheVolumeTakeAThinStrip) {
  MeshBuilder b;
  const float t = 0.2f;
  b.add_box({-t, -t, 0}, {10 + t, 0, 3}, 0);
  b.add_box({-t, 6, 0}, {10 + t, 6 + t, 3}, 0);
  b.add_box({-t, 0, 0}, {0, 6, 3}, 0);
  b.add_box({10, 0, 0}, {10 + t, 6, 3}, 0);
  const NavigableRaster r = navigable_raster(b.mesh(), kBox, 0.8f, 2.f);
  // Cell centres sit 0.05 m from the wall: the first row and column are blocked.
  EXPECT_NEAR(r.area_m2(), 9.8 * 5.8, 1e-4);
}

TEST(Navigable, LeaningSolidsUseTheirWholeHull) {
  MeshBuilder b;
  b.add_oriented_box({5, 3, 1.5f}, {0.1f, 0.1f, 1.5f},
                     Eigen::Matrix3f(Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitY())), 0);
  const NavigableRaster r = navigable_raster(b.mesh(), kBox, 0.8f, 2.f);
  // The tilted post spans about +-0.5 m in x; its hull blocks all of that, which errs on the
  // safe side.
  EXPECT_FALSE(r.free_at({5.4f, 3}));
  EXPECT_FALSE(r.free_at({4.6f, 3}));
  EXPECT_TRUE(r.free_at({5.8f, 3}));
}

}  // namespace
}  // namespace skytopia::scene::procedural
