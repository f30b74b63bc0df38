// The DDS layer: ROS 2 type names, the message conversions, and publish/subscribe between two
// processes on the loopback configuration.
#include "server/dds/dds.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>

#include "engine/core/error.h"
#include "server/dds/messages.h"

namespace skytopia::server::dds {
namespace {

using std::chrono::milliseconds;

TEST(DdsTypes, NamesAreRos2s) {
  // What rmw_cyclonedds_cpp registers for these messages (rosidl's dds_ naming).
  EXPECT_EQ(type_name<Twist>(), "geometry_msgs::msg::dds_::Twist_");
  EXPECT_EQ(type_name<PoseStamped>(), "geometry_msgs::msg::dds_::PoseStamped_");
  EXPECT_EQ(type_name<Odometry>(), "nav_msgs::msg::dds_::Odometry_");
  EXPECT_EQ(type_name<Path>(), "nav_msgs::msg::dds_::Path_");
  EXPECT_EQ(type_name<CompressedImage>(), "sensor_msgs::msg::dds_::CompressedImage_");
  EXPECT_EQ(type_name<EpisodeJob>(), "skytopia_msgs::msg::dds_::EpisodeJob_");
  // ROS 2 topics carry the rt/ prefix on the wire.
  EXPECT_EQ(vehicle_topics("drone1").cmd_vel, "rt/drone1/cmd_vel");
  EXPECT_EQ(StationTopics{}.odom, "rt/skytopia/odom");
}

TEST(DdsTypes, LayoutsAreRos2s) {
  // The members in ROS 2's order and widths, so the CDR bytes are the same.
  EXPECT_EQ(sizeof(Twist), 6 * sizeof(double));
  EXPECT_EQ(offsetof(Odometry, pose), offsetof(Odometry, child_frame_id) + sizeof(char*));
  EXPECT_EQ(sizeof(geometry_msgs_msg_dds__PoseWithCovariance_),
            7 * sizeof(double) + 36 * sizeof(double));
  geometry_msgs_msg_dds__Quaternion_ q{1, 2, 3, 4};
  EXPECT_EQ(q.w, 4);  // x, y, z, w: ROS's order, not ours
}

TEST(DdsMessages, StampsAreWholeControlSteps) {
  EXPECT_EQ(step_of(step_time(0)), 0);
  EXPECT_EQ(step_of(step_time(1)), 1);
  EXPECT_EQ(step_time(50).sec, 1);
  EXPECT_EQ(step_time(51).nanosec, 20000000u);
  EXPECT_EQ(step_of(step_time(123456)), 123456);
  Time odd{0, 10000000};
  EXPECT_EQ(step_of(odd), -1);
}

TEST(DdsMessages, OdometryCarriesTheStateInRosFrames) {
  physics::State s;
  s.position = {1.5f, -2.f, 1.2f};
  s.orientation = Eigen::Quaternionf(Eigen::AngleAxisf(0.7f, Eigen::Vector3f::UnitZ()) *
                                     Eigen::AngleAxisf(0.1f, Eigen::Vector3f::UnitY()));
  s.velocity = {1.f, 0.5f, -0.1f};
  s.angular_velocity = {0.01f, -0.02f, 0.3f};
  const Odometry m = odometry(s, step_time(3));
  EXPECT_STREQ(m.header.frame_id, "world");
  EXPECT_STREQ(m.child_frame_id, "base_link");
  EXPECT_DOUBLE_EQ(m.pose.pose.orientation.w, s.orientation.w());
  // The twist is in the body frame: the body's forward axis sees the world velocity rotated.
  const Eigen::Vector3f body = s.orientation.conjugate() * s.velocity;
  EXPECT_NEAR(m.twist.twist.linear.x, body.x(), 1e-6);
  const physics::State back = state_of(m);
  EXPECT_EQ(back.position, s.position);  // float → double → float is exact
  EXPECT_TRUE(back.orientation.coeffs().isApprox(s.orientation.coeffs(), 1e-7f));
  EXPECT_TRUE(back.velocity.isApprox(s.velocity, 1e-6f));
  EXPECT_EQ(back.angular_velocity, s.angular_velocity);
}

TEST(DdsMessages, TwistsAndPoses) {
  const physics::Command c = command_of(twist({0.5f, -0.25f, 0.75f}));
  EXPECT_EQ(c.vx, 0.5f);
  EXPECT_EQ(c.vy, -0.25f);
  EXPECT_EQ(c.yaw_rate, 0.75f);
  Eigen::Vector3f p;
  float yaw = 0.f;
  pose_of(pose_stamped({1.f, 2.f, 3.f}, -2.5f, step_time(0)), &p, &yaw);
  EXPECT_EQ(p, Eigen::Vector3f(1.f, 2.f, 3.f));
  EXPECT_NEAR(yaw, -2.5f, 1e-6f);
}

TEST(DdsMessages, APathHeadsAlongItself) {
  const RosPath p = ros_path({{0.f, 0.f, 1.f}, {1.f, 0.f, 1.f}, {1.f, 2.f, 1.f}}, step_time(0));
  ASSERT_EQ(p.message.poses._length, 3u);
  EXPECT_EQ(p.message.poses._buffer, p.poses.data());
  float yaw[3];
  Eigen::Vector3f at;
  for (int i = 0; i < 3; ++i) pose_of(p.poses[i], &at, &yaw[i]);
  EXPECT_NEAR(yaw[0], 0.f, 1e-6f);
  EXPECT_NEAR(yaw[1], static_cast<float>(M_PI / 2), 1e-6f);
  EXPECT_NEAR(yaw[2], static_cast<float>(M_PI / 2), 1e-6f);  // the last keeps the heading
  EXPECT_EQ(at, Eigen::Vector3f(1.f, 2.f, 1.f));
}

TEST(DdsMessages, VehicleNamesAreRosTokens) {
  EXPECT_NO_THROW(check_name("drone_1", "--name"));
  EXPECT_THROW(check_name("1drone", "--name"), core::InputError);
  EXPECT_THROW(check_name("a/b", "--name"), core::InputError);
  EXPECT_THROW(check_name("", "--name"), core::InputError);
  EXPECT_THROW(check_domain(231, "--domain"), core::InputError);
}

// Two processes on loopback: the child echoes every Twist on rt/test/in back on rt/test/out.
TEST(DdsPubSub, RoundTripAcrossTwoProcesses) {
  constexpr int kDomain = 46;
  constexpr int kCount = 20;
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    int code = 1;
    try {
      Participant p({.domain = kDomain});
      Reader<Twist> in(p, "rt/test/in", Qos::kReliable);
      Writer<Twist> out(p, "rt/test/out", Qos::kReliable);
      // An echo written before the parent's reader matches would be lost: wait for it first.
      if (!out.wait_matched(1, std::chrono::seconds(20))) _exit(5);
      Sample<Twist> s;
      int echoed = 0;
      const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
      while (echoed < kCount && std::chrono::steady_clock::now() < end)
        if (in.take(&s, milliseconds(100))) {
          Twist t = s.value;
          t.angular.z = -t.angular.z;
          out.write(t);
          ++echoed;
        }
      out.wait_matched(1, milliseconds(100));
      dds_sleepfor(DDS_MSECS(500));  // let the last one be acknowledged
      code = echoed == kCount ? 0 : 3;
    } catch (...) {
      code = 4;
    }
    _exit(code);
  }
  {
    Participant p({.domain = kDomain});
    Writer<Twist> out(p, "rt/test/in", Qos::kReliable);
    Reader<Twist> in(p, "rt/test/out", Qos::kReliable);
    ASSERT_TRUE(out.wait_matched(1, std::chrono::seconds(20))) << "the child never matched";
    ASSERT_TRUE(in.wait_matched(1, std::chrono::seconds(20))) << "the child's echo never matched";
    for (int i = 0; i < kCount; ++i) out.write(twist({0.1f * i, 0.f, 0.5f * i}));
    Sample<Twist> s;
    for (int i = 0; i < kCount; ++i) {
      ASSERT_TRUE(in.take(&s, std::chrono::seconds(20))) << "echo " << i << " missing";
      EXPECT_DOUBLE_EQ(s.value.linear.x, static_cast<double>(0.1f * i));
      EXPECT_DOUBLE_EQ(s.value.angular.z, -static_cast<double>(0.5f * i));
    }
  }
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
}

// A 256² JPEG is bigger than a UDP datagram: it travels in fragments and arrives whole.
TEST(DdsPubSub, AFrameLargerThanADatagramArrivesWhole) {
  Participant a({.domain = 47}), b({.domain = 47});
  Writer<CompressedImage> w(a, "rt/test/camera/compressed", Qos::kReliable);
  Reader<CompressedImage> r(b, "rt/test/camera/compressed", Qos::kReliable);
  ASSERT_TRUE(w.wait_matched(1, std::chrono::seconds(20)) &&
              r.wait_matched(1, std::chrono::seconds(20)));
  std::vector<uint8_t> bytes(150000);
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<uint8_t>(i * 7 + i / 251);
  CompressedImage m{};
  m.header.stamp = step_time(9);
  const std::string format = "jpeg", frame = "camera";
  m.format = str(format);
  m.header.frame_id = str(frame);
  m.data = octets(bytes);
  w.write(m);
  Sample<CompressedImage> s;
  ASSERT_TRUE(r.take(&s, std::chrono::seconds(20)));
  EXPECT_EQ(step_of(s.value.header.stamp), 9);
  EXPECT_EQ(text(s.value.format), "jpeg");
  ASSERT_EQ(s.value.data._length, bytes.size());
  EXPECT_TRUE(std::equal(bytes.begin(), bytes.end(), s.value.data._buffer));
}

}  // namespace
}  // namespace skytopia::server::dds
