// A vehicle in another process or on another machine, flown over DDS: a `skytopia sim-node`, or a
// bridge to a real drone that speaks the same topics (messages.h, VehicleTopics).
//
//   dds::Participant p({.domain = 0});
//   dds::RemoteVehicle drone(p, scene, {.name = "drone1"});
//   eval::EpisodeResult r = runner.run(episode, agent, mode, seed, {}, &drone);
//
// The protocol, one control step at a time:
//   reset  → rt/NAME/reset (EpisodeSpec, with a fresh request id); the vehicle answers on
//            rt/NAME/status with that id and state "ready" (or "error" and why), then publishes
//            its odometry and camera at stamp 0.
//   step   → rt/NAME/cmd_vel (Twist, already limited); the vehicle flies 20 ms and publishes the
//            odometry stamped with the step's time, and its camera view.
// Stamps are episode time, step × 20 ms, so each answer is matched to its step. Contact is judged
// here from the reported position against the scene's SDF and bounds, as the local runner does; a
// simulator stops at the physics step where it happened, so both see the same position. A view
// lost on the best-effort camera topic is replaced by the newest one received (stale_views()).
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "engine/eval/vehicle.h"
#include "server/dds/dds.h"
#include "server/dds/messages.h"

namespace skytopia::server::dds {

struct RemoteVehicleOptions {
  std::string name = "drone";
  /// How long an answer (status, odometry, camera) may take before the flight fails.
  std::chrono::milliseconds timeout{10000};
  physics::QuadrotorParams params{};  ///< its radius is used for contact
  physics::CommandLimits limits = physics::CommandLimits::expert();
};

class RemoteVehicle : public eval::Vehicle {
 public:
  /// `scene` (its SDF and bounds) must outlive the vehicle.
  RemoteVehicle(const Participant& participant, const scene::Scene& scene,
                RemoteVehicleOptions options);

  /// Waits for the vehicle to appear; false when it did not within `timeout`.
  bool wait_present(std::chrono::milliseconds timeout);

  /// Throws core::InputError naming the vehicle when it does not answer in time or refuses.
  void reset(const eval::Episode& episode) override;
  physics::State state() const override { return state_; }
  physics::Contact step(const physics::Command& command) override;
  physics::Command command() const override { return command_; }
  render::Frame view() override;

  int steps() const { return step_; }
  /// Views that were not received for their step and were replaced by an older one.
  int stale_views() const { return stale_; }

 private:
  Odometry* wait_odometry(int step);
  std::string where() const { return "vehicle " + options_.name; }

  const scene::Scene& scene_;
  RemoteVehicleOptions options_;
  VehicleTopics topics_;
  Writer<EpisodeSpec> reset_;
  Writer<Twist> cmd_;
  Reader<VehicleStatus> status_;
  Reader<Odometry> odom_;
  Reader<CompressedImage> camera_;
  Sample<Odometry> odometry_;
  physics::State state_;
  physics::Command command_;
  int step_ = 0;
  int stale_ = 0;
  int latest_view_step_ = -1;
  std::optional<render::Frame> latest_view_;
  uint64_t requests_ = 0;
};

}  // namespace skytopia::server::dds
