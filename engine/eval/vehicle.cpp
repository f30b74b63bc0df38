#include "engine/eval/vehicle.h"

#include "engine/core/error.h"
#include "engine/eval/episode_runner.h"

namespace skytopia::eval {

SimVehicle::SimVehicle(const scene::Scene& scene, render::Renderer* renderer,
                       const RunnerOptions& options)
    : scene_(scene),
      renderer_(renderer),
      camera_(options.camera),
      mount_(options.mount),
      depth_(options.render_depth),
      drone_(options.vehicle, options.limits) {}

void SimVehicle::reset(const Episode& episode) {
  drone_.reset(episode.start_position, episode.start_yaw);
}

physics::Contact SimVehicle::step(const physics::Command& command) {
  drone_.set_command(command);
  for (int k = 0; k < physics::kPhysicsStepsPerControl; ++k) {
    drone_.step();
    const physics::Contact c = physics::check_contact(
        scene_.sdf, scene_.spec.bounds, drone_.state().position, drone_.params().radius);
    if (c != physics::Contact::kNone) return c;
  }
  return physics::Contact::kNone;
}

render::Frame SimVehicle::view() {
  SKY_DEMAND(renderer_ != nullptr);
  const physics::State s = drone_.state();
  return renderer_->render(render::Camera::from_body(camera_, s.position, s.orientation, mount_),
                           {.depth = depth_});
}

}  // namespace skytopia::eval
