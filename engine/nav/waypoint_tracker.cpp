#include "engine/nav/waypoint_tracker.h"

#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "engine/eval/demonstrations.h"

namespace skytopia::nav {
namespace {

constexpr float kPi = 3.14159265358979f;

Eigen::Vector2f rotate(const Eigen::Vector2f& v, float angle) {
  const float c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

}  // namespace

float wrap_angle(float a) {
  while (a > kPi) a -= 2.f * kPi;
  while (a < -kPi) a += 2.f * kPi;
  return a;
}

physics::Command steer(const Eigen::Vector2f& direction, float speed, float yaw_error,
                       const SteeringGains& gains) {
  physics::Command cmd;
  cmd.yaw_rate = std::clamp(gains.yaw_gain * yaw_error, -gains.max_yaw_rate, gains.max_yaw_rate);
  if (direction.norm() > 1e-4f) {
    const Eigen::Vector2f v =
        speed * std::clamp(std::cos(yaw_error), 0.f, 1.f) * direction.normalized();
    cmd.vx = v.x();
    cmd.vy = v.y();
  }
  return cmd;
}

std::vector<physics::Command> track_waypoints(std::span<const Eigen::Vector2f> waypoints,
                                              float spacing_s, int count,
                                              const TrackerOptions& options) {
  SKY_DEMAND(spacing_s > 0.f && options.lookahead_s > 0.f);
  const auto path_at = [&](float t) -> Eigen::Vector2f {
    if (waypoints.empty()) return Eigen::Vector2f::Zero();
    const float u = t / spacing_s;  // 0 at the origin, k + 1 at waypoints[k]
    if (u >= static_cast<float>(waypoints.size())) return waypoints.back();
    const int k = static_cast<int>(std::floor(u));
    const Eigen::Vector2f from = k == 0 ? Eigen::Vector2f::Zero() : waypoints[k - 1];
    return from + (u - static_cast<float>(k)) * (waypoints[k] - from);
  };
  const float dt = 1.f / eval::kDemoRateHz;
  Eigen::Vector2f position = Eigen::Vector2f::Zero();  // in the query's heading frame
  float yaw = 0.f;
  std::vector<physics::Command> out;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector2f to_target = path_at(i * dt + options.lookahead_s) - position;
    const float speed = std::min(options.max_speed, to_target.norm() / options.lookahead_s);
    const float desired = to_target.norm() > 1e-3f ? std::atan2(to_target.y(), to_target.x()) : yaw;
    const physics::Command cmd =
        steer(rotate(to_target, -yaw), speed, wrap_angle(desired - yaw), options.steering);
    out.push_back(cmd);
    position += rotate({cmd.vx, cmd.vy}, yaw) * dt;
    yaw += cmd.yaw_rate * dt;
  }
  return out;
}

}  // namespace skytopia::nav
