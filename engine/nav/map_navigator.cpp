#include "engine/nav/map_navigator.h"

#include <Eigen/Geometry>
#include <cmath>

#include "engine/core/error.h"
#include "engine/nav/map_picture.h"

namespace skytopia::nav {

void MapNavigator::reset() {
  map_.reset();
  plan_.reset();
  track_.clear();
}

std::optional<render::Frame> MapNavigator::picture() const {
  if (!map_) return std::nullopt;
  return map_picture(*map_, track_, plan_);
}

Eigen::Quaternionf observed_attitude(const eval::Observation& obs) {
  return Eigen::Quaternionf(obs.state[9], obs.state[10], obs.state[11], obs.state[12]).normalized();
}

Eigen::Vector3f observed_goal_in_world(const eval::Observation& obs) {
  return observed_attitude(obs) * Eigen::Vector3f(obs.state[6], obs.state[7], obs.state[8]);
}

Eigen::Vector2f point_along(const Path& path, float distance) {
  SKY_DEMAND(!path.points.empty());
  for (size_t i = 1; i < path.points.size(); ++i) {
    const Eigen::Vector2f leg = path.points[i] - path.points[i - 1];
    const float length = leg.norm();
    if (length > 0.f && distance <= length) return path.points[i - 1] + leg * (distance / length);
    distance -= length;
  }
  return path.points.back();
}

// The point the rule flies at: a lookahead along the plan on the most cautious inflation that
// finds one, from the nearest cell outside its margin; else the goal itself (the map's origin),
// on a map forgotten.
Eigen::Vector2f MapNavigator::target(const Eigen::Vector2f& position) {
  const std::vector<float> clearance = map_->clearance();
  for (const float inflation : options_.inflations) {
    const OccupancyGrid grid = map_->grid(clearance, inflation);
    const std::optional<Eigen::Vector2f> from = nearest_free(grid, position, options_.escape);
    if (!from) continue;
    plan_ = plan_path(grid, *from, Eigen::Vector2f::Zero());
    if (!plan_) continue;
    if (plan_->points.front() != position) {  // inside the margin: out of it first
      plan_->points.insert(plan_->points.begin(), position);
      plan_->length = polyline_length(plan_->points);
    }
    return point_along(*plan_, options_.lookahead);
  }
  // The goal is reachable by construction, so a map that shuts the drone in is wrong: start anew.
  map_->forget();
  return Eigen::Vector2f::Zero();
}

std::optional<Eigen::Vector2f> MapNavigator::aim(const std::vector<Eigen::Vector2f>& points,
                                                 const eval::Observation& obs) {
  if (!obs.point_goal) return std::nullopt;
  // The goal is the origin, so the drone sits at minus the goal vector turned into the world.
  const Eigen::Vector2f position = -observed_goal_in_world(obs).head<2>();
  const float yaw = yaw_of(observed_attitude(obs).toRotationMatrix());
  if (!map_) {
    map_.emplace(Eigen::Vector2f::Zero(), position.norm() + options_.extent_margin, options_.map);
    map_->clear(Eigen::Vector2f::Zero(), options_.known_free);
  }
  track_.push_back(position);
  map_->add_view(points, position, yaw, std::atan(options_.reactive.camera.tan_half_fov_x()));
  map_->clear(position, options_.known_free);
  return Eigen::Rotation2Df(-yaw) * (target(position) - position);
}

physics::Command MapNavigator::command(const render::Frame& view, const eval::Observation& obs) {
  const ReactiveOptions& r = options_.reactive;
  const std::vector<Eigen::Vector2f> points = obstacle_points(view, observed_attitude(obs), r);
  return reactive_command(points, aim(points, obs), std::atan(r.camera.tan_half_fov_x()), r);
}

std::vector<physics::Command> MapAgent::act(const eval::Observation& obs) {
  if (obs.image == nullptr || obs.image->depth.empty())
    throw core::InternalError("map-depth was given a view without its depth plane");
  return std::vector<physics::Command>(eval::kChunkSize, navigator_.command(*obs.image, obs));
}

}  // namespace skytopia::nav
