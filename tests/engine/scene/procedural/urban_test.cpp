#include "engine/scene/procedural/urban.h"

#include <gtest/gtest.h>

#include "engine/scene/catalogue.h"
#include "tests/engine/scene/procedural/plan_checks.h"

namespace skytopia::scene::procedural {
namespace {

using testing::check_plan;
using testing::FamilyLimits;
using testing::has_kind;

const FamilyLimits kUrban{{16.f, 45.f}, {26.f, 70.f}, 8.f, 26.f, 500.0, 1820.0};

TEST(Urban, PlansPassTheFamilyChecks) {
  const uint64_t seeds[] = {0, 1, 12345, find_scene("urban-41")->seed};
  for (uint64_t seed : seeds) {
    check_plan(plan_scene(Family::kUrban, seed), kUrban);
  }
}

TEST(Urban, BlocksTrafficAndStreetFurnitureBlockMostStraightLines) {
  testing::check_lines_blocked(Family::kUrban, {200, 201, 202, 203, 204, 205, 206, 207}, 0.7, 0.4);
}

TEST(Urban, StreetsHaveFacadesAndPaving) {
  for (uint64_t seed = 20; seed < 25; ++seed) {
    const ScenePlan plan = plan_scene(Family::kUrban, seed);
    EXPECT_TRUE(has_kind(plan, TextureKind::kPavement));
    EXPECT_TRUE(has_kind(plan, TextureKind::kPlain));  // car paint, glass, markings
    EXPECT_TRUE(has_kind(plan, TextureKind::kFacade) || has_kind(plan, TextureKind::kBrick) ||
                has_kind(plan, TextureKind::kConcrete));
    // The tallest roof is the top of the flight volume.
    EXPECT_NEAR(plan.mesh.bounds().max.z(), plan.bounds.max.z(), 1e-4f);
  }
}

TEST(Urban, BuildingsCloseTheSpaceOnEverySide) {
  const ScenePlan plan = plan_scene(Family::kUrban, 5);
  const Eigen::Vector3d c(plan.bounds.center().x(), plan.bounds.center().y(), 6.0);
  for (const Eigen::Vector3d& d :
       {Eigen::Vector3d(1, 1e-4, 2e-4), Eigen::Vector3d(-1, 1e-4, 2e-4),
        Eigen::Vector3d(1e-4, 1, 2e-4), Eigen::Vector3d(1e-4, -1, 2e-4)}) {
    bool hit = false;
    for (const auto& t : plan.mesh.triangles) {
      hit = hit || testing::ray_hits(c, d, plan.mesh.vertices[t[0]].cast<double>(),
                                     plan.mesh.vertices[t[1]].cast<double>(),
                                     plan.mesh.vertices[t[2]].cast<double>());
    }
    EXPECT_TRUE(hit) << d.transpose();
  }
}

TEST(Urban, SameSeedSameLayout) {
  const SceneLayout a = build_urban(4), b = build_urban(4), c = build_urban(5);
  EXPECT_EQ(a.mesh.mesh().vertices, b.mesh.mesh().vertices);
  EXPECT_EQ(a.mesh.triangle_material(), b.mesh.triangle_material());
  EXPECT_NE(a.mesh.mesh().vertices, c.mesh.mesh().vertices);
}

}  // namespace
}  // namespace skytopia::scene::procedural
