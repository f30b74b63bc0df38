// Indoor scenes: a flat or office floor split into rooms by partitions with doorways, sometimes
// with a corridor, and furnished so that something stands in the flight band between most rooms
// and across most rooms.
//
//   procedural::SceneLayout floor = procedural::build_indoor(seed);
//
// The flight volume is the inside of the shell (floor, four walls, ceiling; 0.2 m slabs), 10..18 x
// 8..14 m, from the floor top to the ceiling; the drone flies at 0.8..2.0 m. The floor is split
// recursively (up to three levels) by 0.15 m partitions, each with one doorway 1.05..1.4 m wide
// under a 2.1 m lintel, half of them with the door standing open beside the opening; no later wall
// comes within 1 m of an earlier doorway's approach, so every room stays reachable. Rooms hold
// shelves, wardrobes and sofas against the walls; tables with chairs (often under a low pendant),
// free-standing screens, columns, potted plants, crates and coat stands in the middle; corridors
// only things along their walls. Obstacles keep 0.9 m apart, wide enough for the planner.
#pragma once

#include <cstdint>

#include "engine/scene/procedural/layout.h"

namespace skytopia::scene::procedural {

/// Geometry, materials and flight volume of scene `seed` of this family.
SceneLayout build_indoor(uint64_t seed);

}  // namespace skytopia::scene::procedural
