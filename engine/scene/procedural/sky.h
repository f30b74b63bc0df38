// The sky and the horizon of an outdoor scene: what a capture shows above and beyond the
// buildings or trees, so that no view is black.
//
//   GaussianCloud sky = procedural::sky_gaussians(plan.bounds, plan.family, light, plan.seed);
//   cloud.append(sky);   // outdoor scenes only; indoor ones have a ceiling
//
// A dome of large flat Gaussians facing its centre, well outside the bounds: a gradient from a
// hazy horizon to a deeper zenith, a glow around the sun and clouds from value noise. Inside it,
// a ring of distant silhouettes: blocks of buildings of varied height for urban scenes, a ragged
// tree line for vegetation, both hazed towards the horizon colour as distance does. None of it
// is solid: it is not in the collision mesh, and it lies beyond the flight volume.
#pragma once

#include <cstdint>

#include "engine/scene/aabb.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/gaussian_cloud.h"
#include "engine/scene/procedural/lighting.h"

namespace skytopia::scene::procedural {

/// The dome's radius for these bounds: beyond every facade and treeline that closes the scene.
float sky_radius(const Aabb& bounds);

/// The sky and horizon Gaussians (SH degree 0) of an outdoor scene; deterministic in `seed`.
GaussianCloud sky_gaussians(const Aabb& bounds, Family family, const Lighting& light,
                            uint64_t seed);

}  // namespace skytopia::scene::procedural
