// Procedural scenes: textured closed solids first, then Gaussians sampled on their surfaces, so
// that appearance and collision always agree.
//
//   const scene::CatalogueEntry* e = scene::find_scene("vegetation-03");
//   procedural::ScenePlan plan = procedural::plan_scene(e->family, e->seed);  // ~ms: mesh, bounds
//   scene::GaussianCloud cloud = procedural::sample_gaussians(plan, &sdf);   // lit surfaces
//   cloud.append(procedural::sky_of(plan));                                 // outdoors
//
// The world frame is z up, metres, with the floor (or ground) top at z = 0. Everything is a pure
// function of (family, seed): the same seed gives the same bytes on the same build.
//
// Families (catalogue version 2: obstacles stand in the 0.8..2.0 m flight band between most pairs
// of free points, so flying straight at a goal mostly collides):
// - indoor: a 10..18 x 8..14 m floor split into rooms by partitions, sometimes with a corridor;
//   each partition has one doorway 1.05..1.4 m wide under a 2.1 m lintel, half of them with the
//   door standing open beside it. Shelves, wardrobes and sofas against the walls; tables with
//   chairs (often under a low pendant), free-standing screens, columns, plants, crates and coat
//   stands in the rooms. Walls and ceilings are often weakly textured.
// - urban: a street (road, kerbed pavements, markings, often a central reservation) or a plaza,
//   16..26 x 45..70 m, closed by rows of buildings. Buildings stand forward of the rows on
//   alternating sides, so the street jogs, and one end turns into an L or is closed by a yard wall
//   with a gate. Each kerb has parked cars and vans or young trees with crowns from 1.2..2 m;
//   traffic, lorries and fenced road works stand in the lanes; pavements carry lamp posts, signs,
//   bollards, benches, bins, planters, bus shelters, kiosks, cafe tables and scaffolding. Plazas
//   have market stalls and low-crowned trees in planters.
// - vegetation: woodland or a garden, 26..38 m a side, closed by a treeline or hedge. Woodland:
//   clearings joined by paths, young conifers, bushes 1.5..2 m high, hedgerows with gaps, trunks
//   of every thickness (some with low limbs in the band) under canopies, saplings, rocks and mossy
//   logs. Gardens: hedges 1.4..2 m high that split the lawn, fruit trees with crowns from 1..2 m,
//   shrubs, beds, paths, a shed, a pergola and benches.
// Obstacles in the band keep 0.9..1 m apart, and the bounds centre at flight altitude is always
// free (a safe spawn). Colours carry baked light (lighting.h) and outdoor scenes get a sky and a
// horizon (sky.h), as captures have.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/scene/aabb.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/collision_mesh.h"
#include "engine/scene/gaussian_cloud.h"
#include "engine/scene/procedural/lighting.h"
#include "engine/scene/procedural/texture.h"
#include "engine/scene/sdf.h"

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

/// Samples exactly plan.gaussian_count Gaussians on the visible surfaces (see surface_sampler.h)
/// and bakes the scene's lighting into their colours (lighting.h); `sdf`, when given, adds
/// ambient occlusion at contacts and corners.
GaussianCloud sample_gaussians(const ScenePlan& plan, const Sdf* sdf = nullptr);

/// What casts the plan's shadows: its top surfaces, over a margin around the bounds outdoors.
HeightField light_occluders(const ScenePlan& plan, const Lighting& light);

/// The sky and horizon of an outdoor plan (sky.h); empty indoors, where the ceiling closes it.
GaussianCloud sky_of(const ScenePlan& plan);

/// The Gaussian budget for a visible surface area: 40'000 * area^0.28, so it grows sub-linearly (a
/// room gets denser Gaussians than a street, which the drone sees from further away); varied by
/// +-10% with the seed, rounded to thousands and clamped to [kMinGaussians, kMaxGaussians].
size_t gaussian_budget(double visible_area_m2, uint64_t seed);

}  // namespace skytopia::scene::procedural
