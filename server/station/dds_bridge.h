// The ground station's topic bus on DDS, for ROS 2 tools and other processes.
//
//   station::DdsBridge bridge(station, {.domain = 0});
//   // $ RMW_IMPLEMENTATION=rmw_cyclonedds_cpp ros2 topic echo /skytopia/odom
//
// Out (dds/messages.h, StationTopics): every flight's frames on rt/skytopia/camera/compressed
// (best effort), its telemetry as nav_msgs/Odometry on rt/skytopia/odom and its commands as
// geometry_msgs/Twist on rt/skytopia/cmd_vel, its goal as a PoseStamped on rt/skytopia/goal_pose
// and its planned path as a nav_msgs/Path on rt/skytopia/plan when it starts, and its events on
// rt/skytopia/events (reliable). The bridge takes them from its
// own bounded subscription to the bus, so a stalled DDS network loses messages and never slows a
// flight.
// In: a PoseStamped on rt/skytopia/fly_to starts a point-goal flight there, with the station's
// default scene and agent; a goal the station refuses is answered by an "error" event naming it.
// Everyone on the DDS domain may do this: the domain is trusted, as it is in ROS 2.
#pragma once

#include <atomic>
#include <memory>
#include <thread>

#include "server/station/ground_station.h"
#include "server/station/topic_bus.h"

namespace skytopia::server::station {

struct BridgeOptions {
  int domain = 0;
  bool accept_goals = true;  ///< take rt/skytopia/fly_to
};

class DdsBridge {
 public:
  /// `station` must outlive the bridge.
  DdsBridge(GroundStation& station, BridgeOptions options);
  /// Stops both threads.
  ~DdsBridge();
  DdsBridge(const DdsBridge&) = delete;
  DdsBridge& operator=(const DdsBridge&) = delete;

  /// Bus messages the bridge dropped because DDS did not keep up.
  uint64_t dropped() const { return sub_.dropped(); }

 private:
  struct Endpoints;
  void publish_loop();
  void goal_loop();

  GroundStation& station_;
  BridgeOptions options_;
  std::unique_ptr<Endpoints> dds_;
  Subscription sub_;
  std::atomic<bool> quit_{false};
  std::thread publisher_, goals_;
};

}  // namespace skytopia::server::station
