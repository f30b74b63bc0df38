// Indoor scenes: a room, a corridor, an L-shaped room or two rooms joined by a door, with
// furniture.
//
//   procedural::SceneLayout room = procedural::build_indoor(seed);
//
// The flight volume is the inside of the shell (floor, four walls, ceiling; 0.2 m slabs), from the
// floor top to the ceiling; the drone flies at 0.8..2.0 m. Inside: crates, shelves with boxes,
// pillars, tables, potted plants, doors and pictures on the walls, lamps under the ceiling.
#pragma once

#include <cstdint>

#include "engine/scene/procedural/layout.h"

namespace skytopia::scene::procedural {

/// Geometry, materials and flight volume of scene `seed` of this family.
SceneLayout build_indoor(uint64_t seed);

}  // namespace skytopia::scene::procedural
