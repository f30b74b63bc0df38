// What an EpisodeRunner flies: the simulated quadrotor in this process, or a vehicle elsewhere
// that answers the same 20 ms control step (server/dds's RemoteVehicle: a sim-node or a bridge).
//
//   eval::SimVehicle drone(scene, renderer, options);
//   drone.reset(episode);
//   physics::Contact c = drone.step({1.f, 0.f, 0.f});   // one control step, two physics steps
//   render::Frame view = drone.view();
#pragma once

#include "engine/eval/episode.h"
#include "engine/physics/contact.h"
#include "engine/physics/quadrotor.h"
#include "engine/render/camera.h"
#include "engine/render/renderer.h"
#include "engine/scene/scene_folder.h"

namespace skytopia::eval {

struct RunnerOptions;

class Vehicle {
 public:
  virtual ~Vehicle() = default;
  /// Hovering at the episode's start, heading its start yaw, with no command.
  virtual void reset(const Episode& episode) = 0;
  /// The state now.
  virtual physics::State state() const = 0;
  /// Flies one control step with `command`, limited as physics::limit_command does. Returns the
  /// first contact of the step; the vehicle stops there.
  virtual physics::Contact step(const physics::Command& command) = 0;
  /// The command the last step executed, after the limits.
  virtual physics::Command command() const = 0;
  /// The camera's view of the state now.
  virtual render::Frame view() = 0;
};

/// The quadrotor of physics/, checked against the scene's SDF and bounds after every physics step
/// and rendered by `renderer` (which may be null when view() is never called).
class SimVehicle : public Vehicle {
 public:
  SimVehicle(const scene::Scene& scene, render::Renderer* renderer, const RunnerOptions& options);
  void reset(const Episode& episode) override;
  physics::State state() const override { return drone_.state(); }
  physics::Contact step(const physics::Command& command) override;
  physics::Command command() const override { return drone_.command(); }
  render::Frame view() override;

 private:
  const scene::Scene& scene_;
  render::Renderer* renderer_;
  render::Intrinsics camera_;
  render::CameraMount mount_;
  bool depth_;
  physics::Quadrotor drone_;
};

}  // namespace skytopia::eval
