// Vegetation scenes: woodland or a garden, closed by a treeline or a tall hedge, cluttered in the
// flight band so that the way between two places is rarely straight.
//
//   procedural::SceneLayout wood = procedural::build_vegetation(seed);
//
// The flight volume is the open ground inside the boundary (26..38 m a side), up to the canopy;
// the drone flies at 0.8..2.0 m. Woodland has two to four clearings joined by L-shaped paths,
// and around them young conifers whose needles start 0.6..1.5 m up, bushes 1.5..2 m high,
// hedgerows broken by gaps, irregular trunks of every thickness (some with low limbs in the band)
// under lumpy canopies, saplings, undergrowth, rocks and fallen logs. Gardens have lawns, paths,
// raised beds with plants, clipped hedges 1.4..2 m high that split the lawn, fruit trees with
// crowns from 1..2 m, shrubs, a few tall trees, a shed, a pergola and benches. Everything in the
// band keeps 0.95 m from everything else, so passages stay flyable.
#pragma once

#include <cstdint>

#include "engine/scene/procedural/layout.h"

namespace skytopia::scene::procedural {

/// Geometry, materials and flight volume of scene `seed` of this family.
SceneLayout build_vegetation(uint64_t seed);

}  // namespace skytopia::scene::procedural
