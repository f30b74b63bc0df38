#include "engine/scene/procedural/indoor.h"

#include <gtest/gtest.h>

#include "engine/scene/catalogue.h"
#include "tests/engine/scene/procedural/plan_checks.h"

namespace skytopia::scene::procedural {
namespace {

using testing::check_plan;
using testing::FamilyLimits;

// A floor of 10..18 x 8..14 m split into rooms and corridors; partitions and furniture take
// part of it.
const FamilyLimits kIndoor{{8.f, 10.f}, {14.f, 18.f}, 2.6f, 3.5f, 50.0, 252.0};

TEST(Indoor, PlansPassTheFamilyChecks) {
  const uint64_t seeds[] = {0, 1, 2, 3, 12345, find_scene("indoor-07")->seed};
  for (uint64_t seed : seeds) {
    check_plan(plan_scene(Family::kIndoor, seed), kIndoor);
  }
}

TEST(Indoor, LayoutsVaryAndSomeWallsAreWeaklyTextured) {
  int small = 0, large = 0, weak_walls = 0;
  for (uint64_t seed = 100; seed < 140; ++seed) {
    const ScenePlan plan = plan_scene(Family::kIndoor, seed);
    const float area = plan.bounds.size().x() * plan.bounds.size().y();
    small += area < 120.f;
    large += area > 180.f;
    // Material 1 is the wall paint (see make_palette); count plans whose walls are plain.
    weak_walls += weakly_textured(plan.materials[1]);
    EXPECT_TRUE(weakly_textured(plan.materials[2])) << "ceilings are plain";
  }
  EXPECT_GE(small, 4);
  EXPECT_GE(large, 4);
  EXPECT_GE(weak_walls, 10);
  EXPECT_LE(weak_walls, 35);
}

TEST(Indoor, WallsAndFurnitureBlockMostStraightLines) {
  testing::check_lines_blocked(Family::kIndoor, {200, 201, 202, 203, 204, 205, 206, 207}, 0.75,
                               0.4);
}

TEST(Indoor, TheRoomIsInsideTheShell) {
  const ScenePlan plan = plan_scene(Family::kIndoor, 7);
  const Aabb& b = plan.bounds;
  // The floor, ceiling and walls bound the flight volume on every side: a ray from the centre
  // along each axis hits a solid right at the bounds.
  const Eigen::Vector3d c = b.center().cast<double>();
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[axis] = sign;
      d += Eigen::Vector3d(1e-4, 2e-4, 3e-4);  // off the box edges
      bool hit = false;
      for (const auto& t : plan.mesh.triangles) {
        hit = hit || testing::ray_hits(c, d, plan.mesh.vertices[t[0]].cast<double>(),
                                       plan.mesh.vertices[t[1]].cast<double>(),
                                       plan.mesh.vertices[t[2]].cast<double>());
      }
      EXPECT_TRUE(hit) << "axis " << axis << " sign " << sign;
    }
  }
}

TEST(Indoor, SameSeedSameLayout) {
  const SceneLayout a = build_indoor(99), b = build_indoor(99), c = build_indoor(98);
  EXPECT_EQ(a.mesh.mesh().vertices, b.mesh.mesh().vertices);
  EXPECT_EQ(a.mesh.mesh().triangles, b.mesh.mesh().triangles);
  EXPECT_EQ(a.mesh.triangle_material(), b.mesh.triangle_material());
  EXPECT_NE(a.mesh.mesh().vertices, c.mesh.mesh().vertices);
}

}  // namespace
}  // namespace skytopia::scene::procedural
