// The demonstration controller for waypoint policies (paper, Appendix "Baseline adaptation"): the
// expert's steering rule applied to predicted waypoints instead of the planner's path, so every
// waypoint baseline is tracked the way the demonstrations were flown.
//
//   std::vector<Eigen::Vector2f> w = ...;   // positions 0.2 s apart, heading frame at the query
//   std::vector<physics::Command> c = nav::track_waypoints(w, 0.2f, 7);   // 7 commands at 50 Hz
//
// Pure: no scene, no state beyond the arguments.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "engine/physics/quadrotor.h"

namespace skytopia::nav {

/// `angle` (rad) wrapped into [−π, π].
float wrap_angle(float angle);

struct SteeringGains {
  float yaw_gain = 2.5f;      ///< 1/s, heading error to yaw rate
  float max_yaw_rate = 1.0f;  ///< rad/s
};

/// The expert's steering rule: fly along `direction` (2-D, heading frame) at `speed`, slowed by
/// cos(yaw_error) and stopped beyond 90°, while turning at yaw_gain · yaw_error within
/// ±max_yaw_rate. A direction shorter than 1e-4 gives no velocity.
physics::Command steer(const Eigen::Vector2f& direction, float speed, float yaw_error,
                       const SteeringGains& gains);

struct TrackerOptions {
  float lookahead_s = 0.3f;  ///< the target is the waypoint path this far ahead in time
  float max_speed = 2.5f;    ///< m/s, the expert's cruise speed
  SteeringGains steering;
};

/// `count` commands at the demonstrations' 50 Hz that follow the path from the origin through
/// waypoints[k] at time (k+1)·spacing_s (past the last one it stays there). Each command aims at
/// the path's point lookahead_s ahead, at the speed that reaches it in that time (at most
/// max_speed), facing it; between commands the pose is dead-reckoned from the commands themselves.
std::vector<physics::Command> track_waypoints(std::span<const Eigen::Vector2f> waypoints,
                                              float spacing_s, int count,
                                              const TrackerOptions& options = {});

}  // namespace skytopia::nav
