// Fuzz target: what arrives from a DDS domain, as the sim-node and the bridge convert it: odometry,
// a velocity command and a goal pose with arbitrary doubles (NaN and infinities included), and a
// vehicle name as --vehicle gives it.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "engine/physics/quadrotor.h"
#include "server/dds/messages.h"
#include "tests/fuzz/fuzz_input.h"

using namespace skytopia;

namespace {

// The next double of the input, 0 once it is used up.
struct Doubles {
  const uint8_t* data;
  size_t size;
  double next() {
    double v = 0;
    if (size >= sizeof v) {
      std::memcpy(&v, data, sizeof v);
      data += sizeof v;
      size -= sizeof v;
    }
    return v;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Doubles in{data, size};
  server::dds::Odometry odom{};
  auto& p = odom.pose.pose;
  p.position = {in.next(), in.next(), in.next()};
  p.orientation = {in.next(), in.next(), in.next(), in.next()};
  odom.twist.twist.linear = {in.next(), in.next(), in.next()};
  odom.twist.twist.angular = {in.next(), in.next(), in.next()};
  server::dds::state_of(odom);
  server::dds::Twist twist{};
  twist.linear = {in.next(), in.next(), in.next()};
  twist.angular = {in.next(), in.next(), in.next()};
  const physics::Command c =
      physics::limit_command(server::dds::command_of(twist), physics::CommandLimits::expert());
  if (!std::isfinite(c.vx) || !std::isfinite(c.vy) || !std::isfinite(c.yaw_rate)) __builtin_trap();
  server::dds::PoseStamped goal{};
  goal.pose.position = {in.next(), in.next(), in.next()};
  goal.pose.orientation = {in.next(), in.next(), in.next(), in.next()};
  Eigen::Vector3f at;
  float yaw = 0;
  server::dds::pose_of(goal, &at, &yaw);
  const std::string name(reinterpret_cast<const char*>(in.data), in.size);
  fuzz::input_errors_only([&] { server::dds::check_name(name, "name"); });
  fuzz::input_errors_only([&] { server::dds::parse_vehicle(name, "--vehicle"); });
  return 0;
}
