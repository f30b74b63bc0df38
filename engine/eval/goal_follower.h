// The goal follower: the simplest point-goal navigator, as in Habitat's simple agents. It turns
// toward the goal vector of the state and flies straight at it, with no map and no images, so it
// collides with whatever stands between. With the goal masked (image and goal-free modes) it
// flies straight ahead. It reads only the observation's state, never the privileged vehicle, and
// is the reference any learned policy should beat.
//
//   eval::GoalFollowerAgent agent;   // eval, serve and compare know it as "goal-follower"
#pragma once

#include <string>
#include <vector>

#include "engine/eval/agent.h"

namespace skytopia::eval {

struct GoalFollowerOptions {
  float cruise_speed = 1.0f;   ///< m/s, the deployment limit
  float max_yaw_rate = 1.0f;   ///< rad/s
  float yaw_gain = 2.0f;       ///< 1/s, heading error to yaw rate
  float turn_in_place = 0.6f;  ///< rad: beyond this heading error it turns without advancing
  float approach_gain = 0.8f;  ///< 1/s: speed = gain × distance near the goal, so it stops there
};

/// The goal follower's command for a body-frame goal vector (x forward, y left, m), or straight
/// ahead at cruise speed without a point goal. GoalFollowerAgent::act is this on the state.
physics::Command goal_follower_command(float goal_x, float goal_y, bool point_goal,
                                       const GoalFollowerOptions& options = {});

class GoalFollowerAgent : public Agent {
 public:
  explicit GoalFollowerAgent(GoalFollowerOptions options = {}) : options_(options) {}
  std::string name() const override { return "goal-follower"; }
  bool uses_images() const override { return false; }
  bool uses_seed() const override { return false; }
  void reset(const Episode&, GoalMode, uint64_t) override {}
  /// One command per query, from the state's goal vector (body frame).
  std::vector<physics::Command> act(const Observation& observation) override;

 private:
  GoalFollowerOptions options_;
};

}  // namespace skytopia::eval
