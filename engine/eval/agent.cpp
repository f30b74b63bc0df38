#include "engine/eval/agent.h"

namespace skytopia::eval {

std::string_view goal_mode_name(GoalMode mode) {
  switch (mode) {
    case GoalMode::kPoint:
      return "point";
    case GoalMode::kImage:
      return "image";
    case GoalMode::kFree:
      return "free";
  }
  return "point";
}

std::optional<GoalMode> parse_goal_mode(std::string_view text) {
  for (GoalMode m : {GoalMode::kPoint, GoalMode::kImage, GoalMode::kFree})
    if (text == goal_mode_name(m)) return m;
  return std::nullopt;
}

StateVector state_vector(const physics::State& s, const Eigen::Vector3f* goal) {
  const Eigen::Quaternionf body_from_world = s.orientation.conjugate();
  const Eigen::Vector3f v = body_from_world * s.velocity;
  const Eigen::Vector3f g =
      goal ? Eigen::Vector3f(body_from_world * (*goal - s.position)) : Eigen::Vector3f::Zero();
  const Eigen::Quaternionf& q = s.orientation;
  return {v.x(),
          v.y(),
          v.z(),
          s.angular_velocity.x(),
          s.angular_velocity.y(),
          s.angular_velocity.z(),
          g.x(),
          g.y(),
          g.z(),
          q.w(),
          q.x(),
          q.y(),
          q.z()};
}

}  // namespace skytopia::eval
