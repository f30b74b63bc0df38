// Vegetation scenes: woodland or a garden, closed by a treeline or a tall hedge.
//
//   procedural::SceneLayout wood = procedural::build_vegetation(seed);
//
// The flight volume is the open ground inside the boundary, up to the canopy; the drone flies at
// 0.8..3.0 m. Woodland has irregular trunks under lumpy canopies, bushes, undergrowth, rocks and
// fallen logs. Gardens have lawns, paths, raised beds with plants, hedges, a few trees and benches.
#pragma once

#include <cstdint>

#include "engine/scene/procedural/layout.h"

namespace skytopia::scene::procedural {

/// Geometry, materials and flight volume of scene `seed` of this family.
SceneLayout build_vegetation(uint64_t seed);

}  // namespace skytopia::scene::procedural
