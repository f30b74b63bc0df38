// Urban scenes: a street or a plaza closed by rows of buildings, with buildings standing forward
// of the rows so that the street jogs, and a corner block (the street turns into an L) or a yard
// wall with a gate at one end.
//
//   procedural::SceneLayout street = procedural::build_urban(seed);
//
// The flight volume is the open space between the facades, from the ground to the tallest roof; the
// drone flies at 0.8..2.0 m. Forward blocks alternate sides and leave at least 6 m, so their
// corners hide what is behind them while the street stays one region. Streets have an asphalt road
// with markings and kerbed pavements, often a central reservation with trees and lamp posts; each
// kerb has parked cars and vans, or young trees whose crowns start 1.2..2 m up. Traffic, lorries
// and fenced road works stand in the lanes; lamp posts, signs, bollards, benches, bins, planters,
// bus shelters, kiosks, cafe tables and scaffolding on the pavements. Plazas are paved throughout
// with a fountain or monument, market stalls and low-crowned trees in planters. Street furniture
// keeps 1 m apart.
#pragma once

#include <cstdint>

#include "engine/scene/procedural/layout.h"

namespace skytopia::scene::procedural {

/// Geometry, materials and flight volume of scene `seed` of this family.
SceneLayout build_urban(uint64_t seed);

}  // namespace skytopia::scene::procedural
