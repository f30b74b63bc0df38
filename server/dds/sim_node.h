// The simulator of one vehicle on a DDS domain, answering RemoteVehicle's protocol
// (remote_vehicle.h): what `skytopia sim-node` runs.
//
//   dds::SimNode node({.scene = "indoor-01", .name = "drone", .domain = 0});
//   node.run(stop);   // until `stop` is set: resets and commands in, odometry and camera out
//
// A reset names the episode's scene and start; the node loads the scene when it is another one,
// checks the start and answers on the status topic ("ready" or "error", never dying of a bad
// reset). Each command steps the vehicle one control step and publishes its odometry, and every
// `camera_every` steps its view as JPEG. After a contact the vehicle stays where it stopped.
#pragma once

#include <atomic>
#include <memory>
#include <string>

#include "engine/eval/episode_runner.h"
#include "engine/eval/vehicle.h"
#include "engine/nav/scene_cache.h"
#include "engine/render/renderer.h"
#include "server/dds/dds.h"
#include "server/dds/messages.h"

namespace skytopia::server::dds {

struct SimNodeOptions {
  std::string scene = "indoor-01";  ///< loaded first; a reset may name another
  std::string name = "drone";       ///< topics rt/NAME/...
  int domain = 0;
  std::string renderer = "auto";
  int threads = 0;  ///< CPU renderer threads (0: all cores)
  int jpeg_quality = 90;
  int camera_every = 1;  ///< control steps per camera image (1: 50 Hz)
};

class SimNode {
 public:
  /// Throws core::InputError naming the scene when it cannot be loaded.
  explicit SimNode(const SimNodeOptions& options);
  /// Serves resets and commands until `stop` is set.
  void run(const std::atomic<bool>& stop);

 private:
  void load(const std::string& id);
  void on_reset(const EpisodeSpec& s);
  void on_command(const physics::Command& c);
  void publish_step();
  void publish_status(const std::string& request, const std::string& state,
                      const std::string& detail);

  SimNodeOptions args_;
  Participant participant_;
  VehicleTopics topics_;
  Reader<EpisodeSpec> reset_;
  Reader<Twist> cmd_;
  Writer<VehicleStatus> status_;
  Writer<Odometry> odom_;
  Writer<CompressedImage> camera_;
  eval::RunnerOptions options_;
  nav::SceneCache scenes_;  // the scene flown now, and its renderer
  std::shared_ptr<nav::CachedScene> scene_;
  std::string scene_id_;
  std::unique_ptr<eval::SimVehicle> vehicle_;
  int step_ = 0;
  bool stopped_ = false;
};

}  // namespace skytopia::server::dds
