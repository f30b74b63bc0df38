// The waypoint tracker: the expert's steering rule, commands on hand-made waypoint paths, and a
// closed-loop run that re-plans from the true pose and reaches the end of a curved path.
#include "engine/nav/waypoint_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace skytopia::nav {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kDt = 1.f / 50.f;

TEST(Steer, SlowsWithTheHeadingErrorAndCapsTheYawRate) {
  const SteeringGains g{2.5f, 1.0f};
  const physics::Command ahead = steer({2.f, 0.f}, 1.5f, 0.f, g);
  EXPECT_FLOAT_EQ(ahead.vx, 1.5f);
  EXPECT_FLOAT_EQ(ahead.vy, 0.f);
  EXPECT_FLOAT_EQ(ahead.yaw_rate, 0.f);

  const physics::Command turning = steer({0.f, 1.f}, 1.f, 0.2f, g);
  EXPECT_NEAR(turning.vy, std::cos(0.2f), 1e-6f);
  EXPECT_FLOAT_EQ(turning.yaw_rate, 0.5f);

  const physics::Command behind = steer({-1.f, 0.f}, 1.f, -2.f, g);
  EXPECT_FLOAT_EQ(behind.vx, 0.f);  // beyond 90°: turn without advancing
  EXPECT_FLOAT_EQ(behind.yaw_rate, -1.f);

  const physics::Command nowhere = steer({0.f, 0.f}, 1.f, 0.f, g);
  EXPECT_FLOAT_EQ(nowhere.vx, 0.f);
  EXPECT_FLOAT_EQ(nowhere.vy, 0.f);
}

TEST(TrackWaypoints, AStraightPathAtOneMetrePerSecondGivesOneMetrePerSecond) {
  std::vector<Eigen::Vector2f> w;
  for (int k = 1; k <= 5; ++k) w.push_back({0.2f * k, 0.f});
  const std::vector<physics::Command> c = track_waypoints(w, 0.2f, 7);
  ASSERT_EQ(c.size(), 7u);
  for (const physics::Command& cmd : c) {
    EXPECT_NEAR(cmd.vx, 1.f, 1e-4f);
    EXPECT_NEAR(cmd.vy, 0.f, 1e-6f);
    EXPECT_NEAR(cmd.yaw_rate, 0.f, 1e-6f);
  }
}

TEST(TrackWaypoints, WaypointsAtTheOriginHoldStillAndFastPathsAreCapped) {
  const std::vector<Eigen::Vector2f> still(5, Eigen::Vector2f::Zero());
  for (const physics::Command& cmd : track_waypoints(still, 0.2f, 7)) {
    EXPECT_FLOAT_EQ(cmd.vx, 0.f);
    EXPECT_FLOAT_EQ(cmd.vy, 0.f);
    EXPECT_FLOAT_EQ(cmd.yaw_rate, 0.f);
  }
  std::vector<Eigen::Vector2f> fast;
  for (int k = 1; k <= 5; ++k) fast.push_back({5.f * k, 0.f});
  EXPECT_FLOAT_EQ(track_waypoints(fast, 0.2f, 1)[0].vx, 2.5f);
}

TEST(TrackWaypoints, APathToTheLeftTurnsLeft) {
  std::vector<Eigen::Vector2f> w;
  for (int k = 1; k <= 5; ++k) w.push_back({0.1f * k, 0.3f * k});
  const std::vector<physics::Command> c = track_waypoints(w, 0.2f, 7);
  for (const physics::Command& cmd : c) {
    EXPECT_GT(cmd.yaw_rate, 0.f);
    EXPECT_GT(cmd.vy, 0.f);
  }
}

// A quarter circle of radius 3 m flown at 1 m/s: re-planning every 7 commands from the true pose,
// with the remaining path in that pose's heading frame, the drone ends at the arc's end.
TEST(TrackWaypoints, ClosedLoopFollowsACurvedPathToItsEnd) {
  const float radius = 3.f, speed = 1.f, length = radius * kPi / 2.f;
  const auto arc = [&](float t) {  // world position at time t, starting at the origin facing +x
    const float a = std::min(t * speed, length) / radius;
    return Eigen::Vector2f(radius * std::sin(a), radius * (1.f - std::cos(a)));
  };
  Eigen::Vector2f p = Eigen::Vector2f::Zero();
  float yaw = 0.f, t = 0.f, worst = 0.f;
  for (int query = 0; query < 60; ++query) {
    std::vector<Eigen::Vector2f> w;
    for (int k = 1; k <= 5; ++k) {
      const Eigen::Vector2f d = arc(t + 0.2f * k) - p;
      w.push_back({std::cos(yaw) * d.x() + std::sin(yaw) * d.y(),
                   -std::sin(yaw) * d.x() + std::cos(yaw) * d.y()});
    }
    for (const physics::Command& cmd : track_waypoints(w, 0.2f, 7)) {
      p += Eigen::Vector2f(std::cos(yaw) * cmd.vx - std::sin(yaw) * cmd.vy,
                           std::sin(yaw) * cmd.vx + std::cos(yaw) * cmd.vy) *
           kDt;
      yaw += cmd.yaw_rate * kDt;
      t += kDt;
      worst = std::max(worst, (p - arc(t)).norm());
    }
  }
  EXPECT_LT((p - arc(length)).norm(), 0.1f);
  EXPECT_LT(worst, 0.5f);  // it keeps up with the path on the way, not only at the end
  EXPECT_NEAR(yaw, kPi / 2.f, 0.15f);
}

}  // namespace
}  // namespace skytopia::nav
