// Labels a policy can learn from its view: what the reactive depth agent (engine/nav/
// reactive_agent.h) would command at each recorded step, from the step's stored depth plane and
// state. The A* expert's commands follow a map the view does not show; these follow only the view's
// geometry and the goal vector (train.labels "reactive").
//
//   std::vector<float> l = policy::reactive_labels(depth, 64, flight.steps);
//   l[(row * 2 + 0) * 3 + d]   // with the goal vector (point and image goals)
//   l[(row * 2 + 1) * 3 + d]   // without a goal (goal-free)
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/eval/demonstrations.h"
#include "engine/render/frame.h"

namespace skytopia::policy {

/// The reactive rule's command (vx, vy, yaw rate) on `view`'s depth plane (metres, 0 where
/// nothing was drawn), seen from the attitude of row `row` of `steps`, toward that row's goal
/// vector when `goal`, else without one.
std::array<float, 3> reactive_label(const render::Frame& view, const eval::FlightSteps& steps,
                                    int row, bool goal);

/// A depth plane in Batch::depth's units (log(1 + d) / log(1 + 25.5 m); above 0.99 the sky or
/// farther) as a size × size view with its depth in metres (0: nothing drawn), the rule's input.
render::Frame depth_view_from_units(const float* unit, int size);

/// `depth` holds the flight's rows of size × size decimetres (255: 25.5 m or more, or the sky), as
/// collection stores them. Returns [rows][2][3]: vx, vy and the yaw rate, with and without the
/// goal.
std::vector<float> reactive_labels(const uint8_t* depth, int size, const eval::FlightSteps& steps);

}  // namespace skytopia::policy
