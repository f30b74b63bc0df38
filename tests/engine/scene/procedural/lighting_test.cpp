// Baked light and the sky on hand-made scenes: a floor, a wall and a table whose shadows and
// corners can be worked out by hand.
#include "engine/scene/procedural/lighting.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "engine/scene/procedural/mesh_builder.h"
#include "engine/scene/procedural/procedural.h"
#include "engine/scene/procedural/sky.h"
#include "engine/scene/sdf_builder.h"

namespace skytopia::scene::procedural {
namespace {

using Eigen::Vector3f;

// A 10 x 10 m floor, a 3 m wall along x = 8 and a table top at 0.7..0.75 m over [2, 3]^2.
CollisionMesh room() {
  MeshBuilder b;
  b.add_box({0, 0, -0.2f}, {10, 10, 0}, 0);
  b.add_box({8, 0, 0}, {8.2f, 10, 3}, 0);
  b.add_box({2, 2, 0.7f}, {3, 3, 0.75f}, 0);
  return b.mesh();
}

const Aabb kRoom{{0, 0, 0}, {10, 10, 3}};

TEST(Lighting, TheHeightFieldHoldsTheTopsBelowTheCap) {
  const HeightField f = height_field(room(), kRoom, 10.f);
  EXPECT_NEAR(f.at({5, 5}), 0.f, 1e-5f);          // floor
  EXPECT_NEAR(f.at({2.5f, 2.5f}), 0.75f, 1e-5f);  // table top
  EXPECT_NEAR(f.at({8.1f, 5}), 3.f, 1e-5f);       // wall
  EXPECT_NEAR(f.top, 3.f, 1e-5f);
  EXPECT_TRUE(std::isinf(f.at({50, 50})));
  // Capped at 1 m, the wall's sides count up to the cap, and its top, above the cap, not at all.
  const HeightField capped = height_field(room(), kRoom, 1.f);
  EXPECT_NEAR(capped.at({8.f, 5}), 1.f, 1e-5f);
  EXPECT_NEAR(capped.top, 1.f, 1e-5f);
}

TEST(Lighting, ShadowsFallWhereSomethingStandsBetweenTheSurfaceAndTheLight) {
  const HeightField f = height_field(room(), kRoom, 10.f);
  const Vector3f up = Vector3f::UnitZ();
  // Light from straight above: under the table is dark, open floor is lit.
  EXPECT_EQ(light_visibility(f, {2.5f, 2.5f, 0}, up, up), 0.f);
  EXPECT_EQ(light_visibility(f, {5, 5, 0}, up, up), 1.f);
  // A sun low in the east (+x) at 30 degrees: the floor just west of the wall is in its shadow
  // (the wall rises 3 m, so the shadow reaches about 5 m), far west of it is lit.
  const Vector3f east = Vector3f(std::cos(0.52f), 0.f, std::sin(0.52f));
  EXPECT_EQ(light_visibility(f, {6.5f, 5, 0}, up, east), 0.f);
  EXPECT_EQ(light_visibility(f, {1.5f, 5, 0}, up, east), 1.f);
}

TEST(Lighting, AmbientOcclusionDarkensInsideCorners) {
  const CollisionMesh m = room();
  const Sdf sdf = sdf_from_mesh(m, kRoom);
  const Vector3f up = Vector3f::UnitZ();
  const float corner = ambient_occlusion(sdf, {7.95f, 5, 0}, up);
  const float open = ambient_occlusion(sdf, {5, 5, 0}, up);
  EXPECT_GT(open, 0.95f);
  EXPECT_LT(corner, open - 0.2f);
  EXPECT_GE(corner, 0.35f);
  EXPECT_EQ(ambient_occlusion(sdf, {5, 5, 20}, up), 1.f);  // above the SDF: nothing known
}

TEST(Lighting, BakingScalesColoursByTheLight) {
  GaussianCloud c;
  c.resize(2);
  for (size_t i = 0; i < 2; ++i) {
    c.rotations[i] = {1, 0, 0, 0};  // normal +z
    for (int ch = 0; ch < 3; ++ch) c.sh_of(i)[ch] = rgb_to_sh_dc(0.5f);
  }
  c.positions[0] = {5, 5, 0};        // open floor
  c.positions[1] = {2.5f, 2.5f, 0};  // under the table
  Lighting light = scene_lighting(Family::kIndoor, 1);
  bake_lighting(&c, light, height_field(room(), kRoom, 2.9f), nullptr);
  const auto rgb = [&](size_t i) { return 0.5f + kShC0 * c.sh_of(i)[0]; };
  EXPECT_GT(rgb(0), 0.5f);  // a lit floor is at least as bright as its texture
  EXPECT_LT(rgb(1), 0.35f);
  EXPECT_NEAR(rgb(1), 0.5f * light.exposure * light.ambient * light.ambient_colour.x(), 1e-4f);
}

TEST(Lighting, OutdoorScenesHaveASunAndIndoorOnesCeilingLight) {
  const Lighting a = scene_lighting(Family::kUrban, 7), b = scene_lighting(Family::kUrban, 8);
  EXPECT_TRUE(a.outdoor);
  EXPECT_NEAR(a.to_light.norm(), 1.f, 1e-5f);
  const float elevation = std::asin(a.to_light.z());
  EXPECT_GE(elevation, 0.5f);
  EXPECT_LE(elevation, 1.06f);
  EXPECT_NE(a.to_light, b.to_light);  // the seed turns the sun
  EXPECT_EQ(a.to_light, scene_lighting(Family::kUrban, 7).to_light);
  EXPECT_FALSE(scene_lighting(Family::kIndoor, 7).outdoor);
}

TEST(Sky, TheDomeAndHorizonLieBeyondTheBoundsAndShadeFromHazeToZenith) {
  const Aabb bounds{{0, 0, 0}, {20, 50, 12}};
  const Lighting light = scene_lighting(Family::kUrban, 3);
  const GaussianCloud sky = sky_gaussians(bounds, Family::kUrban, light, 3);
  ASSERT_GT(sky.size(), 10000u);
  ASSERT_TRUE(sky.consistent());
  const Vector3f centre(10, 25, 0);
  const float radius = sky_radius(bounds);
  float zenith_blue = 0.f;
  for (size_t i = 0; i < sky.size(); ++i) {
    const Vector3f d = sky.positions[i] - centre;
    ASSERT_GT(d.head<2>().norm() + std::max(0.f, d.z()), 0.75f * radius) << i;
    ASSERT_FALSE(bounds.contains(sky.positions[i]));
    const float* dc = sky.sh_of(i);
    const float blue_minus_red = kShC0 * (dc[2] - dc[0]);
    if (d.z() > 0.95f * radius) zenith_blue = std::max(zenith_blue, blue_minus_red);
  }
  EXPECT_GT(zenith_blue, 0.2f);  // the zenith is a deep blue somewhere between the clouds
  // Deterministic, and indoor plans have none.
  const GaussianCloud again = sky_gaussians(bounds, Family::kUrban, light, 3);
  EXPECT_EQ(again.positions, sky.positions);
  EXPECT_EQ(again.sh, sky.sh);
  EXPECT_EQ(sky_of(plan_scene(Family::kIndoor, 3)).size(), 0u);
  EXPECT_GT(sky_of(plan_scene(Family::kVegetation, 3)).size(), 10000u);
}

}  // namespace
}  // namespace skytopia::scene::procedural
