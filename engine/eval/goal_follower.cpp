#include "engine/eval/goal_follower.h"

#include <algorithm>
#include <cmath>

namespace skytopia::eval {

physics::Command goal_follower_command(float gx, float gy, bool point_goal,
                                       const GoalFollowerOptions& p) {
  const float distance = std::hypot(gx, gy);
  if (!point_goal || distance == 0.f) return {p.cruise_speed, 0.f, 0.f};
  const float error = std::atan2(gy, gx);
  const float yaw_rate = std::clamp(p.yaw_gain * error, -p.max_yaw_rate, p.max_yaw_rate);
  const float speed = std::abs(error) > p.turn_in_place
                          ? 0.f
                          : std::min(p.cruise_speed, p.approach_gain * distance) * std::cos(error);
  return {speed, 0.f, yaw_rate};
}

std::vector<physics::Command> GoalFollowerAgent::act(const Observation& o) {
  // State layout (agent.h): body velocity 0..2, body rates 3..5, body goal vector 6..8.
  return {goal_follower_command(o.state[6], o.state[7], o.point_goal, options_)};
}

}  // namespace skytopia::eval
