#include "engine/scene/procedural/vegetation.h"

#include <gtest/gtest.h>

#include "engine/scene/catalogue.h"
#include "tests/engine/scene/procedural/plan_checks.h"

namespace skytopia::scene::procedural {
namespace {

using testing::check_plan;
using testing::FamilyLimits;
using testing::has_kind;

// 26..38 m a side: larger than open woods, since trunks, bushes and hedges take part of the band.
const FamilyLimits kVegetation{{26.f, 26.f}, {38.f, 38.f}, 8.f, 10.f, 400.0, 1444.0};

TEST(Vegetation, PlansPassTheFamilyChecks) {
  const uint64_t seeds[] = {0, 1, 12345, find_scene("vegetation-24")->seed};
  for (uint64_t seed : seeds) {
    check_plan(plan_scene(Family::kVegetation, seed), kVegetation);
  }
}

TEST(Vegetation, ScenesHaveTreesAndFoliage) {
  for (uint64_t seed = 40; seed < 44; ++seed) {
    const ScenePlan plan = plan_scene(Family::kVegetation, seed);
    EXPECT_TRUE(has_kind(plan, TextureKind::kBark));
    EXPECT_TRUE(has_kind(plan, TextureKind::kFoliage));
    EXPECT_TRUE(has_kind(plan, TextureKind::kGrass) || has_kind(plan, TextureKind::kSoil));
    // Trees: some bark triangles reach above the flight band.
    bool tall_bark = false;
    for (size_t t = 0; t < plan.mesh.triangles.size() && !tall_bark; ++t) {
      const Material& m = plan.materials[plan.triangle_material[t]];
      tall_bark = m.kind == TextureKind::kBark &&
                  plan.mesh.vertices[plan.mesh.triangles[t][0]].z() > plan.flight_z_max;
    }
    EXPECT_TRUE(tall_bark) << "seed " << seed;
  }
}

TEST(Vegetation, TrunksBushesAndHedgesBlockMostStraightLines) {
  testing::check_lines_blocked(Family::kVegetation, {200, 201, 202, 203, 204, 205, 206, 207}, 0.72,
                               0.4);
}

TEST(Vegetation, SameSeedSameLayout) {
  const SceneLayout a = build_vegetation(8), b = build_vegetation(8), c = build_vegetation(9);
  EXPECT_EQ(a.mesh.mesh().vertices, b.mesh.mesh().vertices);
  EXPECT_EQ(a.mesh.triangle_material(), b.mesh.triangle_material());
  EXPECT_NE(a.mesh.mesh().vertices, c.mesh.mesh().vertices);
}

}  // namespace
}  // namespace skytopia::scene::procedural
