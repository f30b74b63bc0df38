#include "engine/scene/procedural/procedural.h"

#include <gtest/gtest.h>

#include <cstring>

#include "engine/scene/procedural/surface_sampler.h"
#include "tests/engine/scene/procedural/mesh_checks.h"

namespace skytopia::scene::procedural {
namespace {

template <typename T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

bool same_cloud(const GaussianCloud& a, const GaussianCloud& b) {
  return a.sh_degree == b.sh_degree && same_bytes(a.positions, b.positions) &&
         same_bytes(a.scales, b.scales) && same_bytes(a.rotations, b.rotations) &&
         same_bytes(a.opacities, b.opacities) && same_bytes(a.sh, b.sh);
}

TEST(Procedural, PlansAreDeterministic) {
  for (Family f : {Family::kIndoor, Family::kUrban, Family::kVegetation}) {
    const ScenePlan a = plan_scene(f, 31), b = plan_scene(f, 31);
    EXPECT_EQ(a.family, f);
    EXPECT_EQ(a.seed, 31u);
    EXPECT_TRUE(same_bytes(a.mesh.vertices, b.mesh.vertices));
    EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
    EXPECT_EQ(a.triangle_material, b.triangle_material);
    ASSERT_EQ(a.materials.size(), b.materials.size());
    for (size_t i = 0; i < a.materials.size(); ++i) {
      EXPECT_EQ(a.materials[i].kind, b.materials[i].kind);
      EXPECT_EQ(a.materials[i].base, b.materials[i].base);
      EXPECT_EQ(a.materials[i].accent, b.materials[i].accent);
      EXPECT_EQ(a.materials[i].scale, b.materials[i].scale);
      EXPECT_EQ(a.materials[i].contrast, b.materials[i].contrast);
      EXPECT_EQ(a.materials[i].seed, b.materials[i].seed);
    }
    EXPECT_EQ(a.navigable_area_m2, b.navigable_area_m2);
    EXPECT_EQ(a.gaussian_count, b.gaussian_count);
    EXPECT_EQ(a.bounds.max, b.bounds.max);
  }
  // Another seed, another scene (the family tests check this for every family).
  EXPECT_FALSE(same_bytes(plan_scene(Family::kIndoor, 31).mesh.vertices,
                          plan_scene(Family::kIndoor, 32).mesh.vertices));
}

// A plan with a smaller budget: the sampler runs the same code for any count, and this keeps the
// test quick under sanitizers. catalogue_plans_test samples full-size scenes.
ScenePlan small_plan(Family f, uint64_t seed) {
  ScenePlan plan = plan_scene(f, seed);
  plan.gaussian_count = 30'000;
  return plan;
}

TEST(Procedural, SampledSceneIsByteIdenticalAcrossRuns) {
  const GaussianCloud a = sample_gaussians(small_plan(Family::kIndoor, 5));
  const GaussianCloud b = sample_gaussians(small_plan(Family::kIndoor, 5));
  EXPECT_TRUE(same_cloud(a, b));
  EXPECT_FALSE(same_cloud(a, sample_gaussians(small_plan(Family::kIndoor, 6))));
}

TEST(Procedural, GaussiansCoverTheVisibleSurfaces) {
  const ScenePlan plan = small_plan(Family::kIndoor, 11);
  const GaussianCloud g = sample_gaussians(plan);
  ASSERT_EQ(g.size(), plan.gaussian_count);
  ASSERT_TRUE(g.consistent());
  const Aabb& b = plan.bounds;
  // Every Gaussian is in the bounds; a strided subset is checked against the mesh by brute force
  // (boxes first, so that only nearby triangles are measured).
  std::vector<Aabb> boxes;
  for (const auto& t : plan.mesh.triangles) {
    Aabb box = Aabb::empty();
    for (uint32_t v : t) box.extend(plan.mesh.vertices[v]);
    box.min.array() -= 1e-3f;
    box.max.array() += 1e-3f;
    boxes.push_back(box);
  }
  int off_mesh = 0, outside = 0;
  for (size_t i = 0; i < g.size(); ++i) {
    const Eigen::Vector3f& p = g.positions[i];
    outside +=
        !((p.array() >= b.min.array() - 1e-3f).all() && (p.array() <= b.max.array() + 1e-3f).all());
    if (i % 40 != 0) continue;
    float best = 1e9f;
    for (size_t t = 0; t < boxes.size(); ++t) {
      if (!boxes[t].contains(p)) continue;
      const auto& tri = plan.mesh.triangles[t];
      best = std::min(best, testing::point_triangle_distance(p, plan.mesh.vertices[tri[0]],
                                                             plan.mesh.vertices[tri[1]],
                                                             plan.mesh.vertices[tri[2]]));
    }
    off_mesh += best > 1e-4f;
  }
  EXPECT_EQ(outside, 0);
  EXPECT_EQ(off_mesh, 0);
  for (size_t i = 0; i < g.size(); ++i) {
    ASSERT_NEAR(g.rotations[i].norm(), 1.f, 1e-5f);
    ASSERT_GE(g.opacities[i], 0.8f);
  }
  // Some Gaussians are on each of floor, walls and ceiling: normals point up, sideways and down.
  int up = 0, down = 0, side = 0;
  for (size_t i = 0; i < g.size(); i += 3) {
    const Eigen::Vector4f& r = g.rotations[i];
    const Eigen::Quaternionf q(r[0], r[1], r[2], r[3]);
    const float nz = (q * Eigen::Vector3f::UnitZ()).z();
    up += nz > 0.99f;
    down += nz < -0.99f;
    side += std::abs(nz) < 0.01f;
  }
  EXPECT_GT(up, 100);
  EXPECT_GT(down, 100);
  EXPECT_GT(side, 100);
}

TEST(Procedural, BudgetGrowsWithAreaWithinLimits) {
  EXPECT_EQ(gaussian_budget(1.0, 1), kMinGaussians);
  EXPECT_EQ(gaussian_budget(1e7, 1), kMaxGaussians);
  size_t last = 0;
  for (double area : {300.0, 600.0, 1200.0, 2400.0}) {
    // Same seed, same jitter: the budget is monotone in the area.
    const size_t n = gaussian_budget(area, 9);
    EXPECT_GE(n, last);
    EXPECT_EQ(n % 1000, 0u);
    last = n;
  }
  EXPECT_NE(gaussian_budget(500.0, 1), gaussian_budget(500.0, 2));
}

}  // namespace
}  // namespace skytopia::scene::procedural
