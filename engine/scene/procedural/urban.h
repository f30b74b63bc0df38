// Urban scenes: a street or a plaza closed by a continuous row of buildings.
//
//   procedural::SceneLayout street = procedural::build_urban(seed);
//
// The flight volume is the open space between the facades, from the ground to the tallest roof; the
// drone flies at 0.8..3.0 m. Streets have an asphalt road with markings and kerbed pavements;
// plazas are paved throughout with a fountain or monument. Parked cars and vans, lamp posts, signs,
// benches, bins, bollards and street trees stand in the open space.
#pragma once

#include <cstdint>

#include "engine/scene/procedural/layout.h"

namespace skytopia::scene::procedural {

/// Geometry, materials and flight volume of scene `seed` of this family.
SceneLayout build_urban(uint64_t seed);

}  // namespace skytopia::scene::procedural
