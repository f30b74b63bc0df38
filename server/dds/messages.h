// The ground station's values as ROS 2 messages, and the topic names they travel on.
//
//   dds::Odometry m = dds::odometry(drone.state(), dds::step_time(step));
//   physics::State s = dds::state_of(m);
//   dds::VehicleTopics t = dds::vehicle_topics("drone1");   // rt/drone1/odom, rt/drone1/cmd_vel,
//   ...
//
// Frames follow ROS REP 103/105: the pose is in "world" (z up, as the scene), the twist in the body
// frame "base_link" (FLU). ROS quaternions are x, y, z, w; ours are w, x, y, z in memory, and the
// conversion is done here and nowhere else.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/eval/episode.h"
#include "engine/physics/quadrotor.h"
#include "server/dds/dds.h"

namespace skytopia::server::dds {

using Time = builtin_interfaces_msg_dds__Time_;

inline constexpr const char* kWorldFrame = "world";
inline constexpr const char* kBodyFrame = "base_link";

/// The stamp of control step `step` of an episode: step × 20 ms, exactly.
Time step_time(int step);
/// The control step a stamp is for; -1 when it is not a whole step.
int step_of(const Time& t);
/// A stamp of nanoseconds since the Unix epoch (or since an episode's start).
Time time_of_ns(int64_t ns);
/// Wall-clock time now, as ROS stamps it.
Time wall_time();

/// nav_msgs/Odometry of a vehicle state (frame ids point to static strings).
Odometry odometry(const physics::State& s, const Time& stamp);
/// The state an Odometry describes (thrust is not in it: 0).
physics::State state_of(const Odometry& m);

/// sensor_msgs/CompressedImage of a JPEG in the "camera" frame; points into `jpeg`.
CompressedImage compressed_image(const std::vector<uint8_t>& jpeg, const Time& stamp);

Twist twist(const physics::Command& c);
physics::Command command_of(const Twist& t);

/// A level pose at `p` heading `yaw`, in the world frame.
PoseStamped pose_stamped(const Eigen::Vector3f& p, float yaw, const Time& stamp);
/// The position and heading of a pose (the yaw of its orientation).
void pose_of(const PoseStamped& m, Eigen::Vector3f* p, float* yaw);

/// nav_msgs/Path of a polyline: level poses, each heading to the next point (the last keeps the
/// heading before it). `message` points into `poses`; moving the struct keeps it valid.
struct RosPath {
  std::vector<PoseStamped> poses;
  Path message{};
};
RosPath ros_path(const std::vector<Eigen::Vector3f>& points, const Time& stamp);

/// skytopia_msgs/EpisodeSpec of an episode; points into `episode`, `request_id` and `json`.
EpisodeSpec episode_spec(const eval::Episode& episode, const std::string& request_id,
                         const std::string& json);

/// The topics of one vehicle, under its name.
struct VehicleTopics {
  std::string camera;   ///< rt/NAME/camera/compressed: sensor_msgs/CompressedImage, best effort
  std::string odom;     ///< rt/NAME/odom: nav_msgs/Odometry, reliable
  std::string cmd_vel;  ///< rt/NAME/cmd_vel: geometry_msgs/Twist, reliable
  std::string reset;    ///< rt/NAME/reset: skytopia_msgs/EpisodeSpec, reliable
  std::string status;   ///< rt/NAME/status: skytopia_msgs/VehicleStatus, latched
};
VehicleTopics vehicle_topics(const std::string& name);

/// The ground station's own streams (the bridge), under rt/skytopia/.
struct StationTopics {
  std::string camera = "rt/skytopia/camera/compressed";
  std::string odom = "rt/skytopia/odom";
  std::string cmd_vel = "rt/skytopia/cmd_vel";
  std::string goal = "rt/skytopia/goal_pose";       ///< each flight's goal, at its start
  std::string plan = "rt/skytopia/plan";            ///< nav_msgs/Path: each flight's planned path
  std::string events = "rt/skytopia/events";        ///< skytopia_msgs/FlightEvent
  std::string goal_request = "rt/skytopia/fly_to";  ///< PoseStamped in: fly the default agent there
};

/// The evaluation's topics: jobs to workers, heartbeats and results back.
struct EvalTopics {
  std::string jobs = "rt/skytopia/eval/jobs";
  std::string workers = "rt/skytopia/eval/workers";
  std::string results = "rt/skytopia/eval/results";
};

/// Throws core::InputError naming `input` unless `name` can be a ROS 2 name token: a letter, then
/// letters, digits and underscores, at most 64.
void check_name(const std::string& name, const std::string& input);

/// The vehicle name of a --vehicle value, "dds:NAME". Throws core::InputError naming `input`
/// for anything else.
std::string parse_vehicle(const std::string& value, const std::string& input);

}  // namespace skytopia::server::dds
