#include "server/dds/messages.h"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>

#include "engine/core/error.h"

namespace skytopia::server::dds {

namespace {
constexpr int64_t kStepNs = 20'000'000;  // physics::kControlDt, in integer nanoseconds
}  // namespace

Time time_of_ns(int64_t ns) {
  Time t;
  t.sec = static_cast<int32_t>(ns / 1'000'000'000);
  t.nanosec = static_cast<uint32_t>(ns % 1'000'000'000);
  return t;
}

Time step_time(int step) { return time_of_ns(static_cast<int64_t>(step) * kStepNs); }

int step_of(const Time& t) {
  const int64_t ns = static_cast<int64_t>(t.sec) * 1'000'000'000 + t.nanosec;
  return ns >= 0 && ns % kStepNs == 0 ? static_cast<int>(ns / kStepNs) : -1;
}

Time wall_time() {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::system_clock::now().time_since_epoch());
  return time_of_ns(ns.count());
}

Odometry odometry(const physics::State& s, const Time& stamp) {
  Odometry m{};
  m.header.stamp = stamp;
  m.header.frame_id = const_cast<char*>(kWorldFrame);
  m.child_frame_id = const_cast<char*>(kBodyFrame);
  m.pose.pose.position = {s.position.x(), s.position.y(), s.position.z()};
  const Eigen::Quaternionf& q = s.orientation;
  m.pose.pose.orientation = {q.x(), q.y(), q.z(), q.w()};
  const Eigen::Vector3f v = q.conjugate() * s.velocity;  // world → body
  m.twist.twist.linear = {v.x(), v.y(), v.z()};
  m.twist.twist.angular = {s.angular_velocity.x(), s.angular_velocity.y(), s.angular_velocity.z()};
  return m;
}

physics::State state_of(const Odometry& m) {
  physics::State s;
  const auto& p = m.pose.pose.position;
  s.position = Eigen::Vector3d(p.x, p.y, p.z).cast<float>();
  const auto& o = m.pose.pose.orientation;
  s.orientation = Eigen::Quaterniond(o.w, o.x, o.y, o.z).cast<float>();
  const auto& v = m.twist.twist.linear;
  s.velocity = s.orientation * Eigen::Vector3d(v.x, v.y, v.z).cast<float>();
  const auto& w = m.twist.twist.angular;
  s.angular_velocity = Eigen::Vector3d(w.x, w.y, w.z).cast<float>();
  return s;
}

CompressedImage compressed_image(const std::vector<uint8_t>& jpeg, const Time& stamp) {
  CompressedImage m{};
  m.header.stamp = stamp;
  m.header.frame_id = const_cast<char*>("camera");
  m.format = const_cast<char*>("jpeg");
  m.data = octets(jpeg);
  return m;
}

Twist twist(const physics::Command& c) {
  Twist t{};
  t.linear = {c.vx, c.vy, 0.0};
  t.angular = {0.0, 0.0, c.yaw_rate};
  return t;
}

physics::Command command_of(const Twist& t) {
  return {static_cast<float>(t.linear.x), static_cast<float>(t.linear.y),
          static_cast<float>(t.angular.z)};
}

PoseStamped pose_stamped(const Eigen::Vector3f& p, float yaw, const Time& stamp) {
  PoseStamped m{};
  m.header.stamp = stamp;
  m.header.frame_id = const_cast<char*>(kWorldFrame);
  m.pose.position = {p.x(), p.y(), p.z()};
  m.pose.orientation = {0.0, 0.0, std::sin(0.5 * yaw), std::cos(0.5 * yaw)};
  return m;
}

void pose_of(const PoseStamped& m, Eigen::Vector3f* p, float* yaw) {
  *p = Eigen::Vector3d(m.pose.position.x, m.pose.position.y, m.pose.position.z).cast<float>();
  const auto& o = m.pose.orientation;
  *yaw = static_cast<float>(
      std::atan2(2.0 * (o.w * o.z + o.x * o.y), 1.0 - 2.0 * (o.y * o.y + o.z * o.z)));
}

RosPath ros_path(const std::vector<Eigen::Vector3f>& points, const Time& stamp) {
  RosPath r;
  float yaw = 0.f;
  for (size_t i = 0; i < points.size(); ++i) {
    if (i + 1 < points.size()) {
      const Eigen::Vector3f d = points[i + 1] - points[i];
      if (d.head<2>().squaredNorm() > 0.f) yaw = std::atan2(d.y(), d.x());
    }
    r.poses.push_back(pose_stamped(points[i], yaw, stamp));
  }
  r.message.header.stamp = stamp;
  r.message.header.frame_id = const_cast<char*>(kWorldFrame);
  r.message.poses._maximum = r.message.poses._length = static_cast<uint32_t>(r.poses.size());
  r.message.poses._buffer = r.poses.data();
  r.message.poses._release = false;
  return r;
}

EpisodeSpec episode_spec(const eval::Episode& episode, const std::string& request_id,
                         const std::string& json) {
  EpisodeSpec s{};
  s.request_id = str(request_id);
  s.episode_id = str(episode.episode_id);
  s.scene_id = str(episode.scene_id);
  const Eigen::Vector3f& p = episode.start_position;
  s.start = {p.x(), p.y(), p.z()};
  s.start_yaw = episode.start_yaw;
  const Eigen::Vector3f& g = episode.goal_position;
  s.goal = {g.x(), g.y(), g.z()};
  s.json = str(json);
  return s;
}

VehicleTopics vehicle_topics(const std::string& name) {
  const std::string root = "rt/" + name + "/";
  return {root + "camera/compressed", root + "odom", root + "cmd_vel", root + "reset",
          root + "status"};
}

void check_name(const std::string& name, const std::string& input) {
  bool ok = !name.empty() && name.size() <= 64 && std::isalpha(static_cast<unsigned char>(name[0]));
  for (char c : name) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
  if (!ok)
    throw core::InputError(input, "'" + name +
                                      "' is not a vehicle name: a letter, then letters, digits "
                                      "or underscores (at most 64)");
}

std::string parse_vehicle(const std::string& value, const std::string& input) {
  if (value.rfind("dds:", 0) != 0) throw core::InputError(input, "'" + value + "' is not dds:NAME");
  const std::string name = value.substr(4);
  check_name(name, input);
  return name;
}

}  // namespace skytopia::server::dds
