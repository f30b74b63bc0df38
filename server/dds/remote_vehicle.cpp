#include "server/dds/remote_vehicle.h"

#include <unistd.h>

#include <random>

#include "engine/core/error.h"
#include "engine/render/image_io.h"

namespace skytopia::server::dds {

namespace {
// What is left of the time until `end` (0 or less once it has passed).
std::chrono::milliseconds left_until(std::chrono::steady_clock::time_point end) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(end -
                                                               std::chrono::steady_clock::now());
}
}  // namespace

RemoteVehicle::RemoteVehicle(const Participant& participant, const scene::Scene& scene,
                             RemoteVehicleOptions options)
    : scene_(scene),
      options_(std::move(options)),
      topics_(vehicle_topics(options_.name)),
      reset_(participant, topics_.reset, Qos::kReliable),
      cmd_(participant, topics_.cmd_vel, Qos::kReliable),
      status_(participant, topics_.status, Qos::kLatched),
      odom_(participant, topics_.odom, Qos::kReliable),
      camera_(participant, topics_.camera, Qos::kSensor) {
  check_name(options_.name, "--vehicle");
}

bool RemoteVehicle::wait_present(std::chrono::milliseconds timeout) {
  // Both directions: odometry the node writes before our reader matches it would be lost.
  return detail::wait_until(
      [&] {
        return reset_.matched() > 0 && cmd_.matched() > 0 && status_.matched() > 0 &&
               odom_.matched() > 0;
      },
      timeout);
}

void RemoteVehicle::reset(const eval::Episode& episode) {
  if (!wait_present(options_.timeout))
    throw core::InputError(where(), "is not on the DDS domain (no reader of " + topics_.reset +
                                        "); is `skytopia sim-node --name " + options_.name +
                                        "` running with the same domain?");
  // A request id that no other ground station or earlier run of this one will use.
  const std::string id = std::to_string(::getpid()) + "-" + std::to_string(std::random_device{}()) +
                         "-" + std::to_string(++requests_);
  const std::string no_json;  // a bare reset: the vehicle needs only the start
  const EpisodeSpec spec = episode_spec(episode, id, no_json);
  // What is still queued is from before this reset; the vehicle answers resets in order, so
  // everything that arrives after the write is this episode's.
  {
    Sample<CompressedImage> old_view;
    while (camera_.take(&old_view, std::chrono::milliseconds(0))) {
    }
    while (odom_.take(&odometry_, std::chrono::milliseconds(0))) {
    }
  }
  reset_.write(spec);

  const auto end = std::chrono::steady_clock::now() + options_.timeout;
  Sample<VehicleStatus> s;
  for (;;) {
    const auto left = left_until(end);
    if (left.count() <= 0)
      throw core::InputError(where(), "did not answer the reset for episode " + episode.episode_id +
                                          " within " + std::to_string(options_.timeout.count()) +
                                          " ms");
    if (!status_.take(&s, left)) continue;
    if (text(s.value.request_id) != id) continue;  // an older answer, or another client's
    if (text(s.value.state) != "ready")
      throw core::InputError(where(),
                             "refused episode " + episode.episode_id + ": " + text(s.value.detail));
    break;
  }
  step_ = 0;
  stale_ = 0;
  latest_view_step_ = -1;
  latest_view_.reset();
  command_ = {};
  state_ = state_of(*wait_odometry(0));
}

Odometry* RemoteVehicle::wait_odometry(int step) {
  const auto end = std::chrono::steady_clock::now() + options_.timeout;
  for (;;) {
    const auto left = left_until(end);
    if (left.count() <= 0)
      throw core::InputError(where(), "sent no odometry for step " + std::to_string(step) +
                                          " within " + std::to_string(options_.timeout.count()) +
                                          " ms");
    if (!odom_.take(&odometry_, left)) continue;
    // Earlier steps (a previous episode's tail) are skipped; a later one means ours was lost,
    // which a reliable topic does not do, so it is an error.
    const int got = step_of(odometry_.value.header.stamp);
    if (got == step) return &odometry_.value;
    if (got > step && step > 0)
      throw core::InputError(
          where(), "skipped from step " + std::to_string(step) + " to " + std::to_string(got));
  }
}

physics::Contact RemoteVehicle::step(const physics::Command& command) {
  command_ = physics::limit_command(command, options_.limits);
  cmd_.write(twist(command_));
  state_ = state_of(*wait_odometry(++step_));
  return physics::check_contact(scene_.sdf, scene_.spec.bounds, state_.position,
                                options_.params.radius);
}

render::Frame RemoteVehicle::view() {
  // The newest frame up to this step; wait for this step's own, for a while.
  const auto end = std::chrono::steady_clock::now() + options_.timeout;
  Sample<CompressedImage> s;
  while (latest_view_step_ < step_) {
    const auto left = left_until(end);
    if (left.count() <= 0) break;
    if (!camera_.take(&s, std::min(left, std::chrono::milliseconds(200)))) {
      if (latest_view_ && camera_.matched() == 0) break;
      continue;
    }
    const int got = step_of(s.value.header.stamp);
    if (got < 0 || got > step_ || got < latest_view_step_) continue;
    const auto& d = s.value.data;
    latest_view_ =
        render::decode_image(std::span<const uint8_t>(d._buffer, d._length), topics_.camera);
    latest_view_step_ = got;
  }
  if (!latest_view_)
    throw core::InputError(
        where(), "sent no camera view within " + std::to_string(options_.timeout.count()) + " ms");
  if (latest_view_step_ != step_) ++stale_;
  return *latest_view_;
}

}  // namespace skytopia::server::dds
