// Goal vectors toward the flight's own path (train.goal_vectors "subgoal"): at each recorded row,
// the body-frame vector toward the point `ahead` m further along the flown path, stretched to the
// length of path still to fly to the goal. A guided pilot (policy/guided_agent.h) is given exactly
// this at deployment, the point a planner's path leads to, so it learns to follow a path instead
// of flying at a goal behind a wall. The expert's commands stay the labels; only the state's goal
// vector changes.
//
//   std::vector<float> g = policy::subgoal_vectors(flight.steps, 1.5f);
//   g[row * 3 + i]   // i = 0, 1, 2: x forward, y left, z up in the body frame at the row
//
// Past the last row the path is unknown, so where less than `ahead` of it is left the goal itself
// is the point; the height stays the goal's. Plain C++ and pure.
#pragma once

#include <vector>

#include "engine/eval/demonstrations.h"

namespace skytopia::policy {

/// [rows][3] body-frame subgoal vectors for the rows of `steps`, whose state columns hold the
/// goal vector and the attitude, and whose x, y columns the position.
std::vector<float> subgoal_vectors(const eval::FlightSteps& steps, float ahead);

/// `steps` with the goal-vector columns of every row replaced by `vectors` ([rows][3], as
/// subgoal_vectors gives them), for what reads the goal from the steps (policy/reactive_labels.h).
eval::FlightSteps with_goal_vectors(eval::FlightSteps steps, const std::vector<float>& vectors);

}  // namespace skytopia::policy
