// The quadrotor's closed-loop behaviour: velocity steps, command limits, yaw rate, altitude hold,
// attitude, hover, determinism and robustness to bad commands.
#include "engine/physics/quadrotor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/rng.h"

namespace skytopia::physics {
namespace {

constexpr float kHoldZ = 1.2f;

int steps(float seconds) { return static_cast<int>(std::lround(seconds / kPhysicsDt)); }

// World velocity in the heading (yaw-only) frame, the frame commands are given in.
Eigen::Vector2f heading_velocity(const State& s) {
  const float c = std::cos(s.yaw()), sn = std::sin(s.yaw());
  return {c * s.velocity.x() + sn * s.velocity.y(), -sn * s.velocity.x() + c * s.velocity.y()};
}

// ZYX Euler angles of the body: positive pitch puts the nose (body x) below the horizon,
// positive roll puts the left side (body y) above it.
float pitch(const State& s) { return std::asin(-(s.orientation * Eigen::Vector3f::UnitX()).z()); }
float roll(const State& s) {
  const Eigen::Matrix3f r = s.orientation.toRotationMatrix();
  return std::atan2(r(2, 1), r(2, 2));
}

float world_yaw_rate(const State& s) { return (s.orientation * s.angular_velocity).z(); }

struct StepFigures {
  float rise_time = std::numeric_limits<float>::infinity();  // first reaching 90%, s
  float peak = 0.f;                                          // largest along the command, m/s
  float final_speed = 0.f;
  float max_cross = 0.f;      // largest speed across the command, m/s
  float max_alt_error = 0.f;  // m
};

// Flies a step from hover to `command` (no yaw rate) for `seconds` and records the response
// along and across the commanded direction, in the heading frame of the start.
StepFigures fly_step(const Command& command, float seconds, const CommandLimits& limits) {
  constexpr float kYaw = 0.7f;
  Quadrotor drone(QuadrotorParams{}, limits);
  drone.reset({0.5f, -1.f, kHoldZ}, kYaw);
  drone.set_command(command);
  const Eigen::Vector2f cmd(drone.command().vx, drone.command().vy);
  const Eigen::Vector2f along = cmd.normalized();
  const Eigen::Vector2f across(-along.y(), along.x());
  StepFigures f;
  for (int i = 1; i <= steps(seconds); ++i) {
    drone.step();
    const State s = drone.state();
    const Eigen::Vector2f v = Eigen::Rotation2Df(-kYaw) * s.velocity.head<2>();
    const float speed = v.dot(along);
    if (speed >= 0.9f * cmd.norm()) f.rise_time = std::min(f.rise_time, i * kPhysicsDt);
    f.peak = std::max(f.peak, speed);
    f.final_speed = speed;
    f.max_cross = std::max(f.max_cross, std::abs(v.dot(across)));
    f.max_alt_error = std::max(f.max_alt_error, std::abs(s.position.z() - kHoldZ));
  }
  return f;
}

void expect_good_step(const StepFigures& f, float speed) {
  EXPECT_LE(f.rise_time, 1.0f);
  EXPECT_LE(f.peak, 1.15f * speed) << "overshoot";
  EXPECT_NEAR(f.final_speed, speed, 0.05f * speed) << "not settled";
  EXPECT_LE(f.max_cross, 0.05f * speed);
  EXPECT_LE(f.max_alt_error, 0.05f);
}

TEST(QuadrotorTest, ForwardStepReachesCommandedVelocity) {
  expect_good_step(fly_step({1.f, 0.f, 0.f}, 3.f, CommandLimits::deployment()), 1.f);
}

TEST(QuadrotorTest, SidewaysStepReachesCommandedVelocity) {
  expect_good_step(fly_step({0.f, 1.f, 0.f}, 3.f, CommandLimits::deployment()), 1.f);
  expect_good_step(fly_step({0.f, -1.f, 0.f}, 3.f, CommandLimits::deployment()), 1.f);
}

TEST(QuadrotorTest, CruiseStepReachesCommandedVelocity) {
  expect_good_step(fly_step({2.5f, 0.f, 0.f}, 4.f, CommandLimits::expert()), 2.5f);
  expect_good_step(fly_step({-1.5f, 2.f, 0.f}, 4.f, CommandLimits::expert()), 2.5f);
}

TEST(QuadrotorTest, SettlesWithinFivePercent) {
  Quadrotor drone;
  drone.reset({0.f, 0.f, kHoldZ}, 0.f);
  drone.set_command({1.f, 0.f, 0.f});
  for (int i = 0; i < steps(1.5f); ++i) drone.step();
  for (int i = 0; i < steps(3.f); ++i) {
    drone.step();
    ASSERT_NEAR(heading_velocity(drone.state()).x(), 1.f, 0.05f) << "at step " << i;
  }
}

TEST(QuadrotorTest, CommandsAreClampedToEachPreset) {
  for (const CommandLimits& limits : {CommandLimits::expert(), CommandLimits::deployment()}) {
    Quadrotor drone(QuadrotorParams{}, limits);
    drone.set_command({10.f, 10.f, 5.f});
    EXPECT_NEAR(std::hypot(drone.command().vx, drone.command().vy), limits.max_speed, 1e-5f);
    EXPECT_FLOAT_EQ(drone.command().vx, drone.command().vy) << "direction kept";
    EXPECT_FLOAT_EQ(drone.command().yaw_rate, limits.max_yaw_rate);

    drone.set_command({0.f, -7.f, -5.f});
    EXPECT_FLOAT_EQ(drone.command().vx, 0.f);
    EXPECT_FLOAT_EQ(drone.command().vy, -limits.max_speed);
    EXPECT_FLOAT_EQ(drone.command().yaw_rate, -limits.max_yaw_rate);

    const Command inside{0.3f * limits.max_speed, -0.2f * limits.max_speed, 0.5f};
    drone.set_command(inside);
    EXPECT_EQ(drone.command().vx, inside.vx);
    EXPECT_EQ(drone.command().vy, inside.vy);
    EXPECT_EQ(drone.command().yaw_rate, inside.yaw_rate);

    // And it flies at the clamped speed.
    drone.reset({0.f, 0.f, kHoldZ}, 0.f);
    drone.set_command({20.f, 0.f, 0.f});
    for (int i = 0; i < steps(4.f); ++i) drone.step();
    EXPECT_NEAR(drone.state().velocity.norm(), limits.max_speed, 0.05f * limits.max_speed);
  }
}

TEST(QuadrotorTest, SetLimitsAppliesToLaterCommands) {
  Quadrotor drone(QuadrotorParams{}, CommandLimits::expert());
  drone.set_limits(CommandLimits::deployment());
  drone.set_command({2.f, 0.f, 0.f});
  EXPECT_FLOAT_EQ(drone.command().vx, CommandLimits::deployment().max_speed);
}

TEST(QuadrotorTest, YawRateTracksCommandAndNeverExceedsLimit) {
  Quadrotor drone;
  drone.reset({0.f, 0.f, kHoldZ}, 0.f);
  const float limit = drone.limits().max_yaw_rate;
  float fastest = 0.f;
  for (float sign : {1.f, -1.f, 1.f}) {
    drone.set_command({0.f, 0.f, sign * 5.f});
    for (int i = 1; i <= steps(2.f); ++i) {
      drone.step();
      const float w = world_yaw_rate(drone.state());
      fastest = std::max(fastest, std::abs(w));
      if (i >= steps(0.5f)) {
        EXPECT_NEAR(w, sign * limit, 0.05f * limit) << "at step " << i;
      }
    }
  }
  EXPECT_LE(fastest, limit * 1.02f);
  EXPECT_GE(fastest, limit * 0.98f);
}

TEST(QuadrotorTest, YawRateBelowLimitTurnsByTheIntegratedAngle) {
  Quadrotor drone;
  drone.reset({0.f, 0.f, kHoldZ}, 0.2f);
  drone.set_command({0.f, 0.f, 0.5f});
  for (int i = 0; i < steps(2.f); ++i) drone.step();
  EXPECT_NEAR(world_yaw_rate(drone.state()), 0.5f, 0.01f);
  drone.set_command({});
  for (int i = 0; i < steps(2.f); ++i) drone.step();
  // 2 s at 0.5 rad/s, less what the spin-up lag costs.
  EXPECT_NEAR(drone.state().yaw(), 0.2f + 1.f, 0.08f);
  EXPECT_NEAR(world_yaw_rate(drone.state()), 0.f, 0.01f);
}

TEST(QuadrotorTest, YawWrapsAroundPi) {
  Quadrotor drone;
  drone.reset({0.f, 0.f, kHoldZ}, 3.0f);
  EXPECT_NEAR(drone.state().yaw(), 3.0f, 1e-5f);
  drone.set_command({0.f, 0.f, 1.f});
  for (int i = 0; i < steps(1.f); ++i) drone.step();
  const float yaw = drone.state().yaw();
  EXPECT_LT(yaw, -2.f) << "crossed +pi into negative angles";
  EXPECT_NEAR(world_yaw_rate(drone.state()), 1.f, 0.02f);
}

TEST(QuadrotorTest, AltitudeHeldDuringStepsAndYaw) {
  const Command commands[] = {
      {2.5f, 0.f, 0.f}, {0.f, -2.5f, 0.f}, {0.f, 0.f, 1.f}, {2.5f, 0.f, 1.f}, {-2.5f, 0.f, -1.f}};
  for (const Command& c : commands) {
    Quadrotor drone;
    drone.reset({0.f, 0.f, kHoldZ}, -0.4f);
    EXPECT_EQ(drone.hold_altitude(), kHoldZ);
    drone.set_command(c);
    float worst = 0.f;
    for (int i = 0; i < steps(5.f); ++i) {
      drone.step();
      worst = std::max(worst, std::abs(drone.state().position.z() - kHoldZ));
    }
    EXPECT_LT(worst, 0.05f) << c.vx << " " << c.vy << " " << c.yaw_rate;
  }
}

TEST(QuadrotorTest, NoseDownWhileAcceleratingForwardLevelAtSteadySpeed) {
  Quadrotor drone;
  drone.reset({0.f, 0.f, kHoldZ}, 1.1f);
  drone.set_command({1.f, 0.f, 0.f});
  float max_pitch = -1.f;
  for (int i = 0; i < steps(0.5f); ++i) {
    drone.step();
    max_pitch = std::max(max_pitch, pitch(drone.state()));
    EXPECT_GE(pitch(drone.state()), -0.01f) << "nose up while accelerating, step " << i;
    EXPECT_NEAR(roll(drone.state()), 0.f, 0.01f);
  }
  EXPECT_GT(max_pitch, 0.15f);
  for (int i = 0; i < steps(3.f); ++i) drone.step();
  // At constant speed only drag is left to balance: a few degrees.
  EXPECT_GT(pitch(drone.state()), 0.f);
  EXPECT_LT(pitch(drone.state()), 0.06f);
  EXPECT_NEAR(roll(drone.state()), 0.f, 0.01f);

  // Braking tilts the nose up.
  drone.set_command({});
  float min_pitch = 1.f;
  for (int i = 0; i < steps(0.5f); ++i) {
    drone.step();
    min_pitch = std::min(min_pitch, pitch(drone.state()));
  }
  EXPECT_LT(min_pitch, -0.15f);
}

TEST(QuadrotorTest, RollsLeftSideDownWhileAcceleratingLeft) {
  Quadrotor drone;
  drone.reset({0.f, 0.f, kHoldZ}, 0.f);
  drone.set_command({0.f, 1.f, 0.f});
  float min_roll = 1.f;
  for (int i = 0; i < steps(0.5f); ++i) {
    drone.step();
    min_roll = std::min(min_roll, roll(drone.state()));
  }
  // FLU: a negative roll about body x tips the body z axis towards +y.
  EXPECT_LT(min_roll, -0.15f);
}

TEST(QuadrotorTest, TiltStaysWithinLimit) {
  Quadrotor drone;
  drone.reset({0.f, 0.f, kHoldZ}, 0.f);
  float worst = 0.f;
  for (int k = 0; k < 8; ++k) {
    drone.set_command({k % 2 ? 2.5f : -2.5f, 0.f, k % 2 ? 1.f : -1.f});
    for (int i = 0; i < steps(1.f); ++i) {
      drone.step();
      const float tilt =
          std::acos(std::min(1.f, (drone.state().orientation * Eigen::Vector3f::UnitZ()).z()));
      worst = std::max(worst, tilt);
    }
  }
  // The limit is on the commanded tilt; the attitude loop may pass it by a little.
  EXPECT_LT(worst, drone.params().max_tilt + 0.05f);
  EXPECT_GT(worst, drone.params().max_tilt - 0.1f) << "a 5 m/s reversal should need full tilt";
}

TEST(QuadrotorTest, HoverIsStationary) {
  Quadrotor drone;
  const Eigen::Vector3f start(1.f, 2.f, 1.5f);
  drone.reset(start, 0.4f);
  const State s0 = drone.state();
  EXPECT_FLOAT_EQ(s0.thrust, drone.params().mass * kGravity);
  EXPECT_NEAR(s0.yaw(), 0.4f, 1e-6f);
  for (int i = 0; i < 1000; ++i) drone.step();
  const State s = drone.state();
  EXPECT_LT((s.position - start).norm(), 1e-5f);
  EXPECT_LT(s.velocity.norm(), 1e-5f);
  EXPECT_LT(s.angular_velocity.norm(), 1e-5f);
  EXPECT_NEAR(s.yaw(), 0.4f, 1e-5f);
  EXPECT_NEAR(s.thrust, drone.params().mass * kGravity, 1e-6f);
}

TEST(QuadrotorTest, ResetClearsMotionAndCommand) {
  Quadrotor drone;
  drone.reset({0.f, 0.f, kHoldZ}, 0.f);
  drone.set_command({2.f, 1.f, 1.f});
  for (int i = 0; i < 150; ++i) drone.step();
  drone.reset({3.f, 4.f, 0.8f}, -1.f);
  EXPECT_EQ(drone.command().vx, 0.f);
  EXPECT_EQ(drone.command().yaw_rate, 0.f);
  EXPECT_EQ(drone.hold_altitude(), 0.8f);
  const State s = drone.state();
  EXPECT_EQ(s.position, Eigen::Vector3f(3.f, 4.f, 0.8f));
  EXPECT_EQ(s.velocity, Eigen::Vector3f::Zero());
  EXPECT_EQ(s.angular_velocity, Eigen::Vector3f::Zero());
  EXPECT_NEAR(s.yaw(), -1.f, 1e-6f);
  EXPECT_NEAR((s.orientation * Eigen::Vector3f::UnitZ()).z(), 1.f, 1e-6f) << "level";
  for (int i = 0; i < 100; ++i) drone.step();
  EXPECT_LT((drone.state().position - Eigen::Vector3f(3.f, 4.f, 0.8f)).norm(), 1e-5f);
}

bool identical(const State& a, const State& b) {
  return a.position == b.position && a.orientation.coeffs() == b.orientation.coeffs() &&
         a.velocity == b.velocity && a.angular_velocity == b.angular_velocity &&
         a.thrust == b.thrust;
}

// Runs `drone` through a seeded command sequence, one command every control step.
State fly_sequence(Quadrotor* drone, unsigned seed) {
  core::Rng rng(seed);
  const auto u = [&] { return rng.uniform(-3.f, 3.f); };
  drone->reset({0.f, 0.f, kHoldZ}, 0.3f);
  for (int i = 0; i < 1000; ++i) {
    if (i % kPhysicsStepsPerControl == 0) drone->set_command({u(), u(), u()});
    drone->step();
  }
  return drone->state();
}

TEST(QuadrotorTest, SameCommandsGiveBitIdenticalStates) {
  Quadrotor a, b;
  const State sa = fly_sequence(&a, 7);
  const State sb = fly_sequence(&b, 7);
  EXPECT_TRUE(identical(sa, sb));
  EXPECT_GT(sa.velocity.norm(), 0.1f) << "the sequence should have moved the drone";
  // Replaying on a reused drone gives the same bits too: reset leaves nothing behind.
  EXPECT_TRUE(identical(fly_sequence(&a, 7), sa));
  EXPECT_FALSE(identical(fly_sequence(&a, 8), sa));
}

TEST(QuadrotorTest, NonFiniteCommandBecomesZero) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  Quadrotor drone;
  drone.reset({0.f, 0.f, kHoldZ}, 0.f);
  drone.set_command({nan, inf, -inf});
  EXPECT_EQ(drone.command().vx, 0.f);
  EXPECT_EQ(drone.command().vy, 0.f);
  EXPECT_EQ(drone.command().yaw_rate, 0.f);
  drone.set_command({1.f, nan, 0.3f});
  EXPECT_EQ(drone.command().vx, 1.f);
  EXPECT_EQ(drone.command().vy, 0.f);
  EXPECT_EQ(drone.command().yaw_rate, 0.3f);
  for (int i = 0; i < 500; ++i) {
    drone.set_command({i % 3 ? nan : 1.f, i % 5 ? inf : 0.f, i % 2 ? -inf : nan});
    drone.step();
    const State s = drone.state();
    ASSERT_TRUE(s.position.allFinite() && s.velocity.allFinite() &&
                s.orientation.coeffs().allFinite() && s.angular_velocity.allFinite() &&
                std::isfinite(s.thrust))
        << "step " << i;
  }
}

TEST(QuadrotorTest, BodyVelocityIsWorldVelocityInBodyAxes) {
  Quadrotor drone;
  drone.reset({0.f, 0.f, kHoldZ}, 1.57079633f);  // facing +y
  drone.set_command({1.f, 0.f, 0.f});
  for (int i = 0; i < steps(3.f); ++i) drone.step();
  const State s = drone.state();
  EXPECT_NEAR(s.velocity.y(), 1.f, 0.05f);
  EXPECT_NEAR(s.velocity.x(), 0.f, 0.02f);
  EXPECT_NEAR(s.body_velocity().x(), 1.f, 0.05f);
  EXPECT_NEAR(s.body_velocity().y(), 0.f, 0.02f);
}

}  // namespace
}  // namespace skytopia::physics

namespace skytopia::physics {
namespace {

TEST(QuadrotorHeading, IsTheYawLeftAfterLevellingTheBody) {
  State s;
  const float yaw = 0.7f;
  const Eigen::Quaternionf turn(Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()));
  s.orientation = turn;
  EXPECT_NEAR(s.heading(), yaw, 1e-6f);
  EXPECT_NEAR(s.yaw(), yaw, 1e-6f);
  // Tilted about a horizontal axis at 45° to the body: the body x axis swings in azimuth, but the
  // smallest levelling rotation undoes the tilt exactly, so the heading stays at `yaw`.
  const Eigen::Vector3f axis = turn * Eigen::Vector3f(1, 1, 0).normalized();
  s.orientation = Eigen::Quaternionf(Eigen::AngleAxisf(0.6f, axis)) * turn;
  EXPECT_NEAR(s.heading(), yaw, 1e-5f);
  EXPECT_GT(std::abs(s.yaw() - yaw), 0.05f);
}

}  // namespace
}  // namespace skytopia::physics
