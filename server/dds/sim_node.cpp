#include "server/dds/sim_node.h"

#include <cstdio>

#include "engine/core/error.h"
#include "engine/physics/contact.h"
#include "engine/render/image_io.h"

namespace skytopia::server::dds {

SimNode::SimNode(const SimNodeOptions& a)
    : args_(a),
      participant_({.domain = a.domain}),
      topics_(vehicle_topics(a.name)),
      reset_(participant_, topics_.reset, Qos::kReliable),
      cmd_(participant_, topics_.cmd_vel, Qos::kReliable),
      status_(participant_, topics_.status, Qos::kLatched),
      odom_(participant_, topics_.odom, Qos::kReliable),
      camera_(participant_, topics_.camera, Qos::kSensor),
      scenes_({.backend = render::parse_backend(a.renderer), .threads = a.threads, .capacity = 1}) {
  load(a.scene);
}

void SimNode::run(const std::atomic<bool>& stop) {
  publish_status("", "ready", "waiting for a reset on " + topics_.reset);
  std::printf("skytopia sim-node %s: scene %s on DDS domain %d (%s, %s)\n", args_.name.c_str(),
              scene_id_.c_str(), args_.domain, topics_.odom.c_str(), topics_.camera.c_str());
  std::fflush(stdout);
  Sample<EpisodeSpec> spec;
  Sample<Twist> twist;
  while (!stop) {
    // Resets before commands. A client sends a reset only once its last command has been
    // answered, so no command of the old episode can wait behind it.
    if (reset_.take(&spec, std::chrono::milliseconds(0))) {
      on_reset(spec.value);
      continue;
    }
    if (cmd_.take(&twist, std::chrono::milliseconds(20))) on_command(command_of(twist.value));
  }
}

void SimNode::load(const std::string& id) {
  scene_ = scenes_.get(id);
  scene_id_ = id;
}

void SimNode::on_reset(const EpisodeSpec& s) {
  const std::string request = text(s.request_id);
  const std::string scene = text(s.scene_id);
  try {
    if (scene != scene_id_) load(scene);
    const Eigen::Vector3f start = Eigen::Vector3d(s.start.x, s.start.y, s.start.z).cast<float>();
    if (physics::check_contact(scene_->scene.sdf, scene_->scene.spec.bounds, start,
                               options_.vehicle.radius) != physics::Contact::kNone)
      throw core::InputError("episode " + text(s.episode_id),
                             "start is in an obstacle or outside the bounds");
    eval::Episode e;
    e.episode_id = text(s.episode_id);
    e.scene_id = scene;
    e.start_position = start;
    e.start_yaw = static_cast<float>(s.start_yaw);
    vehicle_ = std::make_unique<eval::SimVehicle>(scene_->scene, &scene_->renderer(), options_);
    vehicle_->reset(e);
    step_ = 0;
    stopped_ = false;
    publish_status(request, "ready", "episode " + e.episode_id);
    publish_step();
  } catch (const std::exception& e) {
    // The client's mistake (an unknown scene, a start in a wall): answer it, carry on.
    vehicle_.reset();
    publish_status(request, "error", e.what());
    std::fprintf(stderr, "skytopia sim-node: reset refused: %s\n", e.what());
  }
}

void SimNode::on_command(const physics::Command& c) {
  if (!vehicle_) return;  // no episode yet
  // After a contact the vehicle stays where it stopped; the client ends the episode.
  if (!stopped_) stopped_ = vehicle_->step(c) != physics::Contact::kNone;
  ++step_;
  publish_step();
}

void SimNode::publish_step() {
  const Time stamp = step_time(step_);
  const physics::State s = vehicle_->state();
  odom_.write(odometry(s, stamp));
  if (step_ % args_.camera_every != 0) return;
  const std::vector<uint8_t> jpeg = render::encode_jpeg(vehicle_->view(), args_.jpeg_quality);
  camera_.write(compressed_image(jpeg, stamp));
}

void SimNode::publish_status(const std::string& request, const std::string& state,
                             const std::string& detail) {
  VehicleStatus st{};
  st.vehicle = str(args_.name);
  st.request_id = str(request);
  st.scene_id = str(scene_id_);
  st.state = str(state);
  st.detail = str(detail);
  status_.write(st);
}

}  // namespace skytopia::server::dds
