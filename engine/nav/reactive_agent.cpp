#include "engine/nav/reactive_agent.h"

#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "engine/nav/waypoint_tracker.h"

namespace skytopia::nav {

std::vector<Eigen::Vector2f> obstacle_points(const render::Frame& view,
                                             const Eigen::Quaternionf& attitude,
                                             const ReactiveOptions& o) {
  SKY_DEMAND(view.depth.size() == view.pixels());
  const float scale = static_cast<float>(view.width) / static_cast<float>(o.camera.width);
  const float fx = o.camera.fx * scale, fy = o.camera.fy * scale;
  const float cx = o.camera.cx * scale, cy = o.camera.cy * scale;
  // The camera's axes (OpenCV: x right, y down, z forward) in the level heading frame.
  const Eigen::Matrix3f body = attitude.normalized().toRotationMatrix();
  const float yaw = yaw_of(body);
  Eigen::Matrix3f body_from_opencv;
  body_from_opencv << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3f level_from_camera =
      Eigen::AngleAxisf(-yaw, Eigen::Vector3f::UnitZ()).toRotationMatrix() * body *
      Eigen::AngleAxisf(o.mount.pitch, Eigen::Vector3f::UnitY()).toRotationMatrix() *
      body_from_opencv;
  std::vector<Eigen::Vector2f> points;
  for (int v = 0; v < view.height; v += o.stride)
    for (int u = 0; u < view.width; u += o.stride) {
      const float z = view.depth[static_cast<size_t>(v) * view.width + u];
      if (z <= 0) continue;  // nothing drawn: open sky
      const Eigen::Vector3f p = level_from_camera * Eigen::Vector3f((u + 0.5f - cx) / fx * z,
                                                                    (v + 0.5f - cy) / fy * z, z);
      if (std::abs(p.z()) <= o.band && p.head<2>().norm() <= o.range) points.push_back(p.head<2>());
    }
  return points;
}

float free_distance(const std::vector<Eigen::Vector2f>& points, float bearing, float half_width,
                    float range) {
  const float c = std::cos(bearing), s = std::sin(bearing);
  float nearest = range;
  for (const Eigen::Vector2f& p : points) {
    const float ahead = c * p.x() + s * p.y();
    const float side = -s * p.x() + c * p.y();
    if (ahead > 0 && std::abs(side) < half_width) nearest = std::min(nearest, ahead);
  }
  return nearest;
}

namespace {

// Turns on the spot toward `bearing`.
physics::Command turn_to(float bearing, const ReactiveOptions& o) {
  return {0.f, 0.f, std::clamp(o.yaw_gain * bearing, -o.max_yaw_rate, o.max_yaw_rate)};
}

}  // namespace

physics::Command reactive_command(const std::vector<Eigen::Vector2f>& points,
                                  const std::optional<Eigen::Vector2f>& goal, float half_fov,
                                  const ReactiveOptions& o) {
  const float goal_bearing = goal ? std::atan2(goal->y(), goal->x()) : 0.f;
  const float goal_distance = goal ? goal->norm() : o.range;
  const float limit = half_fov - o.edge;
  if (std::abs(goal_bearing) > limit) return turn_to(goal_bearing, o);
  // The open bearing nearest the goal's; failing one, the freest.
  const float need = std::min(goal_distance, o.lookahead);
  constexpr int kBearings = 41;
  float best = 0.f, best_free = -1.f, freest = 0.f, freest_free = -1.f;
  float best_offset = 1e9f;
  for (int i = 0; i < kBearings; ++i) {
    const float bearing = -limit + 2 * limit * static_cast<float>(i) / (kBearings - 1);
    const float free = free_distance(points, bearing, o.half_width, o.range);
    if (free > freest_free) {
      freest = bearing;
      freest_free = free;
    }
    const float offset = std::abs(bearing - goal_bearing);
    if (free >= need && offset < best_offset) {
      best = bearing;
      best_free = free;
      best_offset = offset;
    }
  }
  if (best_free < 0) {
    best = freest;
    best_free = freest_free;
  }
  // Nothing open enough to move into: look for a way on the side that is freer.
  if (best_free <= o.margin) return turn_to(best >= 0 ? limit : -limit, o);
  const float speed = std::min(
      {o.cruise_speed, o.speed_gain * (best_free - o.margin), o.speed_gain * goal_distance});
  return steer(Eigen::Vector2f(std::cos(best), std::sin(best)), speed, best,
               {.yaw_gain = o.yaw_gain, .max_yaw_rate = o.max_yaw_rate});
}

physics::Command reactive_command(const render::Frame& view, const eval::Observation& obs,
                                  const ReactiveOptions& options) {
  const Eigen::Quaternionf attitude(obs.state[9], obs.state[10], obs.state[11], obs.state[12]);
  std::optional<Eigen::Vector2f> goal;
  if (obs.point_goal) goal = Eigen::Vector2f(obs.state[6], obs.state[7]);
  const float half_fov = std::atan(options.camera.tan_half_fov_x());
  return reactive_command(obstacle_points(view, attitude, options), goal, half_fov, options);
}

std::vector<physics::Command> ReactiveAgent::act(const eval::Observation& obs) {
  if (obs.image == nullptr || obs.image->depth.empty())
    throw core::InternalError("reactive-depth was given a view without its depth plane");
  return std::vector<physics::Command>(eval::kChunkSize,
                                       reactive_command(*obs.image, obs, options_));
}

}  // namespace skytopia::nav
