#include "engine/scene/procedural/procedural.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/error.h"
#include "engine/core/rng.h"
#include "engine/scene/procedural/indoor.h"
#include "engine/scene/procedural/navigable.h"
#include "engine/scene/procedural/sky.h"
#include "engine/scene/procedural/surface_sampler.h"
#include "engine/scene/procedural/urban.h"
#include "engine/scene/procedural/vegetation.h"

namespace skytopia::scene::procedural {
namespace {

// Salts that give the layout, the budget and the sampler independent streams of one seed, so that
// changing how one stage draws numbers leaves the others' output alone.
constexpr uint64_t kBudgetSalt = 0xB0D6;
constexpr uint64_t kSamplerSalt = 0x5A3F;
// How far around the bounds outdoor occluders are looked for: a 12 m building at 30 degrees of
// sun shades the street 20 m away.
constexpr float kOccluderMargin = 20.f;

}  // namespace

size_t gaussian_budget(double visible_area_m2, uint64_t seed) {
  // 40'000 * A^0.28 gives ~200k for a 10 x 10 m room (~370 m^2 seen) and the full 400k for a street
  // canyon (~4000 m^2): rooms are seen from close up and need the finer sampling (~4 cm against
  // ~10 cm), while a linear rule would starve streets or waste Gaussians on rooms.
  core::Rng rng = core::Rng(seed).fork(kBudgetSalt);
  const double jitter = 0.9 + 0.2 * rng.uniform();
  const double raw = 40'000.0 * std::pow(std::max(visible_area_m2, 1.0), 0.28) * jitter;
  const auto rounded = static_cast<size_t>(std::llround(raw / 1000.0)) * 1000;
  return std::clamp(rounded, kMinGaussians, kMaxGaussians);
}

ScenePlan plan_scene(Family family, uint64_t seed) {
  SceneLayout layout;
  switch (family) {
    case Family::kIndoor:
      layout = build_indoor(seed);
      break;
    case Family::kUrban:
      layout = build_urban(seed);
      break;
    case Family::kVegetation:
      layout = build_vegetation(seed);
      break;
  }
  ScenePlan plan;
  plan.family = family;
  plan.seed = seed;
  plan.mesh = layout.mesh.mesh();
  plan.triangle_material = layout.mesh.triangle_material();
  plan.materials = std::move(layout.materials);
  plan.bounds = layout.bounds;
  plan.flight_z_min = layout.flight_z_min;
  plan.flight_z_max = layout.flight_z_max;
  SKY_DEMAND(plan.triangle_material.size() == plan.mesh.triangles.size());
  SKY_DEMAND(plan.flight_z_min >= plan.bounds.min.z() && plan.flight_z_max <= plan.bounds.max.z());

  plan.navigable_area_m2 =
      navigable_raster(plan.mesh, plan.bounds, plan.flight_z_min, plan.flight_z_max).area_m2();
  const double visible = patch_area(visible_patches(plan.mesh, plan.bounds));
  plan.gaussian_count = gaussian_budget(visible, seed);
  return plan;
}

GaussianCloud sample_gaussians(const ScenePlan& plan, const Sdf* sdf) {
  const std::vector<SurfacePatch> patches = visible_patches(plan.mesh, plan.bounds);
  const uint64_t seed = core::Rng(plan.seed).fork(kSamplerSalt).next();
  GaussianCloud cloud = sample_surface(patches, plan.mesh, plan.triangle_material, plan.materials,
                                       plan.gaussian_count, seed);
  const Lighting light = scene_lighting(plan.family, plan.seed);
  bake_lighting(&cloud, light, light_occluders(plan, light), sdf);
  return cloud;
}

HeightField light_occluders(const ScenePlan& plan, const Lighting& light) {
  // Outdoors the buildings or trees beyond the bounds shade them too; indoors the ceiling is the
  // light, not an occluder.
  Aabb area = plan.bounds;
  const float margin = light.outdoor ? kOccluderMargin : 0.f;
  area.min.head<2>().array() -= margin;
  area.max.head<2>().array() += margin;
  const float cap =
      light.outdoor ? std::numeric_limits<float>::infinity() : plan.bounds.max.z() - 0.05f;
  return height_field(plan.mesh, area, cap);
}

GaussianCloud sky_of(const ScenePlan& plan) {
  const Lighting light = scene_lighting(plan.family, plan.seed);
  if (!light.outdoor) return GaussianCloud{};
  return sky_gaussians(plan.bounds, plan.family, light, plan.seed);
}

}  // namespace skytopia::scene::procedural
