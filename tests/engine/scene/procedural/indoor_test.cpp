#include "engine/scene/procedural/indoor.h"

#include <gtest/gtest.h>

#include "engine/scene/catalogue.h"
#include "tests/engine/scene/procedural/plan_checks.h"

namespace skytopia::scene::procedural {
namespace {

using testing::check_plan;
using testing::FamilyLimits;

// Corridors are 2.4..3.6 m wide and 14..24 m long; rooms 6..15 m a side.
const FamilyLimits kIndoor{{2.4f, 6.f}, {15.f, 24.f}, 2.6f, 3.5f, 25.0, 225.0};

TEST(Indoor, PlansPassTheFamilyChecks) {
  const uint64_t seeds[] = {0, 1, 2, 3, 12345, find_scene("indoor-07")->seed};
  for (uint64_t seed : seeds) {
    check_plan(plan_scene(Family::kIndoor, seed), kIndoor);
  }
}

TEST(Indoor, LayoutsVaryAndSomeWallsAreWeaklyTextured) {
  int corridors = 0, weak_walls = 0;
  for (uint64_t seed = 100; seed < 140; ++seed) {
    const ScenePlan plan = plan_scene(Family::kIndoor, seed);
    const Eigen::Vector3f size = plan.bounds.size();
    corridors += std::min(size.x(), size.y()) < 4.f;
    // Material 1 is the wall paint (see make_palette); count plans whose walls are plain.
    weak_walls += weakly_textured(plan.materials[1]);
    EXPECT_TRUE(weakly_textured(plan.materials[2])) << "ceilings are plain";
  }
  EXPECT_GE(corridors, 3);
  EXPECT_LE(corridors, 20);
  EXPECT_GE(weak_walls, 10);
  EXPECT_LE(weak_walls, 35);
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
