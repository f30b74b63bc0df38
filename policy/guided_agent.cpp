#include "policy/guided_agent.h"

#include <cmath>

#include "engine/core/error.h"

namespace skytopia::policy {
namespace {

// The bearing (rad, left positive) a reactive command flies along; one that only turns points
// to the edge of the view it turns toward.
float command_bearing(const physics::Command& c, float half_fov) {
  if (std::hypot(c.vx, c.vy) > 1e-4f) return std::atan2(c.vy, c.vx);
  return c.yaw_rate == 0.f ? 0.f : std::copysign(half_fov, c.yaw_rate);
}

// The reactive options for the predicted plane, which is small: every pixel is read.
nav::ReactiveOptions dense_options() {
  nav::ReactiveOptions o;
  o.stride = 1;
  return o;
}

nav::MapOptions map_options() {
  nav::MapOptions m;
  m.reactive = dense_options();
  return m;
}

}  // namespace

GuidedAgent::GuidedAgent(const std::string& depth_net, std::unique_ptr<eval::Agent> pilot,
                         std::string name)
    : eyes_(depth_net),
      navigator_(map_options()),
      pilot_(std::move(pilot)),
      name_(std::move(name)),
      reactive_(dense_options()) {
  SKY_DEMAND(pilot_ != nullptr);
  if (name_.empty()) name_ = pilot_->name() + "-map";
}

void GuidedAgent::reset(const eval::Episode& episode, eval::GoalMode mode, uint64_t seed) {
  navigator_.reset();
  pilot_->reset(episode, mode, seed);
}

Eigen::Vector2f GuidedAgent::aim(const render::Frame& depth, const eval::Observation& obs) {
  const std::vector<Eigen::Vector2f> points =
      nav::obstacle_points(depth, nav::observed_attitude(obs), reactive_);
  const float half_fov = std::atan(reactive_.camera.tan_half_fov_x());
  if (const std::optional<Eigen::Vector2f> ahead = navigator_.aim(points, obs)) {
    // Toward the lookahead point, as far as the plan still runs, so the pilot does not slow down
    // for a goal 1.5 m off.
    const float norm = ahead->norm();
    const std::optional<nav::Path>& plan = navigator_.plan();
    if (!plan || norm == 0.f) return *ahead;
    return *ahead * (std::max(norm, plan->length) / norm);
  }
  const float bearing =
      command_bearing(nav::reactive_command(points, std::nullopt, half_fov, reactive_), half_fov);
  return free_aim_ * Eigen::Vector2f(std::cos(bearing), std::sin(bearing));
}

std::vector<physics::Command> GuidedAgent::act(const eval::Observation& obs) {
  if (obs.image == nullptr) throw core::InternalError(name() + " was given no view");
  const Eigen::Vector2f ahead = aim(eyes_.see(*obs.image), obs);
  // The aim is level; the goal vector is in the body frame, and keeps the goal's height.
  const Eigen::Quaternionf attitude = nav::observed_attitude(obs);
  Eigen::Vector3f world = nav::observed_goal_in_world(obs);
  world.head<2>() = Eigen::Rotation2Df(nav::yaw_of(attitude.toRotationMatrix())) * ahead;
  if (!obs.point_goal) world.z() = 0.f;
  const Eigen::Vector3f goal = attitude.conjugate() * world;
  eval::Observation guided = obs;
  guided.point_goal = true;
  for (int i = 0; i < 3; ++i) guided.state[6 + i] = goal[i];
  return pilot_->act(guided);
}

}  // namespace skytopia::policy
