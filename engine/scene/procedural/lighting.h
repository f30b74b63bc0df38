// Baked lighting: the light a real capture records in its colours, put into procedural scenes, so
// that edges, contacts and depth read from shading as they do in a photograph.
//
//   const procedural::Lighting light = procedural::scene_lighting(plan.family, plan.seed);
//   const procedural::HeightField tops = procedural::height_field(plan.mesh, plan.bounds, cap);
//   procedural::bake_lighting(&cloud, light, tops, &sdf);   // scales every Gaussian's colour
//
// Outdoors one sun (its direction drawn from the seed, 30-60 degrees up) casts shadows, traced
// through a height field of the scene's top surfaces, so buildings, vans and tree crowns shade
// what lies under them; the sky adds a bluish ambient. Indoors the ceiling lights are a hemisphere
// above: floors and table tops get the most, walls less, and whatever has furniture above it is in
// the furniture's shadow. Ambient occlusion from the SDF darkens contacts and inside corners. Each
// Gaussian is lit by its position and its normal (its local z axis); the result is a pure function
// of the inputs.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/scene/aabb.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/collision_mesh.h"
#include "engine/scene/gaussian_cloud.h"
#include "engine/scene/sdf.h"

namespace skytopia::scene::procedural {

struct Lighting {
  Eigen::Vector3f to_light{0.f, 0.f, 1.f};  ///< unit, towards the sun (or the ceiling)
  float ambient = 0.4f;                     ///< share of the light that reaches everything
  /// 0: a hard terminator (the sun); 1: a hemisphere light (n.l = -1 still gets none, 0 half).
  float wrap = 0.f;
  Eigen::Vector3f direct_colour{1.f, 0.96f, 0.88f};
  Eigen::Vector3f ambient_colour{0.88f, 0.93f, 1.05f};
  float exposure = 1.15f;  ///< scales the sum, so a sunlit floor keeps about its texture colour
  bool outdoor = true;
};

/// The lighting of a scene: a sun for urban and vegetation scenes, ceiling light indoors.
Lighting scene_lighting(Family family, uint64_t seed);

/// The highest solid surface over each cell of a horizontal grid, ignoring what lies above `cap`
/// (the ceiling, for indoor light). Cells with nothing are at -infinity.
struct HeightField {
  Eigen::Vector2f origin = Eigen::Vector2f::Zero();  ///< centre of cell (0, 0)
  float cell = 0.1f;
  int nx = 0, ny = 0;
  float top = 0.f;            ///< the highest height anywhere
  std::vector<float> height;  ///< [ny][nx], x fastest

  /// The height at the cell nearest `p`; -infinity outside the grid.
  float at(const Eigen::Vector2f& p) const;
};

/// Rasterises every triangle (faces and edges, so vertical walls count) over `area`, clipped at
/// `cap`.
HeightField height_field(const CollisionMesh& mesh, const Aabb& area, float cap, float cell = 0.1f);

/// How much of the light from `to_light` reaches surface point `p` with normal `n`, 0..1: soft
/// shadows through the height field, with a penumbra that widens with the occluder's distance.
float light_visibility(const HeightField& tops, const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                       const Eigen::Vector3f& to_light);

/// Ambient occlusion at `p` with normal `n` from the SDF, 0.35..1 (1 where the SDF does not
/// reach).
float ambient_occlusion(const Sdf& sdf, const Eigen::Vector3f& p, const Eigen::Vector3f& n);

/// Scales each Gaussian's colour by the light at its position and normal. `sdf` may be null (no
/// ambient occlusion).
void bake_lighting(GaussianCloud* cloud, const Lighting& light, const HeightField& tops,
                   const Sdf* sdf);

}  // namespace skytopia::scene::procedural
