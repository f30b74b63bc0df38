// Procedural scenes: textured closed solids first, then Gaussians sampled on their surfaces, so
// that appearance and collision always agree.
//
//   const scene::CatalogueEntry* e = scene::find_scene("vegetation-03");
//   procedural::ScenePlan plan = procedural::plan_scene(e->family, e->seed);  // ~ms: mesh, bounds
//   scene::GaussianCloud cloud = procedural::sample_gaussians(plan);          //
//   plan.gaussian_count
//
// The world frame is z up, metres, with the floor (or ground) top at z = 0. Everything is a pure
// function of (family, seed): the same seed gives the same bytes on the same build.
//
// Families:
// - indoor: a room (6..15 m a side), a corridor, an L-shaped room or two rooms joined by a door;
//   walls, floor and ceiling are slabs around the flight volume; crates, shelves, pillars, tables,
//   potted plants, pictures and lamps inside. Walls and ceilings are often weakly textured.
// - urban: a street (road, kerbed pavements, markings) or a plaza, 16..26 x 45..70 m, closed by a
//   continuous row of buildings with brick, concrete or windowed facades; parked cars, lamp posts,
//   benches, bins, bollards, street trees.
// - vegetation: woodland or a garden, 24..36 m a side, closed by a treeline or hedge; irregular
//   trunks under canopies, bushes, undergrowth, rocks, logs; beds, hedges and paths in gardens.
// Obstacles keep flyable gaps, and the bounds centre at flight altitude is always free (a safe
// spawn).
#pragma once

#include <cstdint>
#include <vector>

#include "engine/scene/aabb.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/collision_mesh.h"
#include "engine/scene/gaussian_cloud.h"
#include "engine/scene/procedural/texture.h"

namespace skytopia::scene::procedural {

/// Layout and collision geometry of a scene: everything but the Gaussians.
struct ScenePlan {
  Family family = Family::kIndoor;
  uint64_t seed = 0;
  /// Union of closed solids (slabs, walls, ceilings, obstacles) with outward normals.
  CollisionMesh mesh;
  std::vector<uint16_t> triangle_material;  ///< [triangles] index into `materials`
  std::vector<Material> materials;
  /// The flight volume: leaving it is out of bounds. Its bottom is the floor top (z = 0); it holds
  /// everything navigable, and its sides and top touch the walls, facades or hedges that close it.
  Aabb bounds;
  float flight_z_min = 0.8f;  ///< altitude band the drone flies in, metres above the floor
  float flight_z_max = 2.f;
  /// Free area of the flight band (navigable_raster with 0.1 m inflation and a 0.1 m raster), m^2.
  double navigable_area_m2 = 0.0;
  /// Gaussians sample_gaussians() will make: 100'000..400'000, from the visible area and the seed.
  size_t gaussian_count = 0;
};

inline constexpr size_t kMinGaussians = 100'000;
inline constexpr size_t kMaxGaussians = 400'000;

/// Builds the layout of scene `seed` of `family`. Cheap: ~1 ms in release, ~35 ms for the densest
/// woodland.
ScenePlan plan_scene(Family family, uint64_t seed);

/// Samples exactly plan.gaussian_count Gaussians on the visible surfaces (see surface_sampler.h).
GaussianCloud sample_gaussians(const ScenePlan& plan);

/// The Gaussian budget for a visible surface area: 40'000 * area^0.28, so it grows sub-linearly (a
/// room gets denser Gaussians than a street, which the drone sees from further away); varied by
/// +-10% with the seed, rounded to thousands and clamped to [kMinGaussians, kMaxGaussians].
size_t gaussian_budget(double visible_area_m2, uint64_t seed);

}  // namespace skytopia::scene::procedural
