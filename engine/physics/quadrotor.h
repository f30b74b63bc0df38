// A Tello-class quadrotor: a Bullet rigid body driven by a geometric velocity controller.
//
//   physics::Quadrotor drone(physics::QuadrotorParams{}, physics::CommandLimits::expert());
//   drone.reset({x, y, 1.2f}, yaw);            // hovering, holding z = 1.2 m
//   drone.set_command({1.0f, 0.f, 0.3f});      // body-frame vx, vy (m/s), yaw rate (rad/s)
//   for (int i = 0; i < kPhysicsStepsPerControl; ++i) drone.step();   // one 20 ms control step
//   physics::State s = drone.state();
//
// Rates (DESIGN.md): physics at 100 Hz, commands at 50 Hz. The controller follows Aerial Gym's
// lee_velocity_control: a desired acceleration from the velocity error (plus an altitude-hold term,
// since commands carry no vertical velocity) sets the collective thrust along the body z axis and
// the desired attitude, so the body tilts to accelerate and the camera tilts with it. Thrust lags
// its set point through a first-order motor model; drag is linear plus quadratic in the velocity.
//
// Commands are given in the heading frame: the body levelled by its smallest rotation, so tilting
// never changes what a command means. Its yaw equals State::yaw() when level and differs by at
// most ~0.2 rad at full diagonal tilt. The commanded yaw rate turns that heading (about body z at
// constant tilt); the heading target integrates it and is held against drift.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>

namespace skytopia::physics {

inline constexpr float kPhysicsDt = 0.01f;  ///< 100 Hz
inline constexpr int kPhysicsStepsPerControl = 2;
inline constexpr float kControlDt = kPhysicsDt * kPhysicsStepsPerControl;  ///< 50 Hz
inline constexpr float kGravity = 9.81f;

/// Everything that defines the vehicle, in one place. Defaults: a DJI Tello-class drone.
struct QuadrotorParams {
  float mass = 0.08f;   ///< kg
  float radius = 0.1f;  ///< body radius, m: collision when the SDF at the centre is below it
  Eigen::Vector3f inertia{6.0e-5f, 6.0e-5f, 1.0e-4f};  ///< principal moments, kg m^2
  float max_thrust_to_weight = 2.2f;
  float max_tilt = 0.6f;               ///< rad, limit on the commanded tilt
  float thrust_time_constant = 0.03f;  ///< s, first-order motor lag on collective thrust
  float torque_time_constant = 0.02f;  ///< s, first-order lag on body torques
  Eigen::Vector3f linear_drag{0.02f, 0.02f, 0.03f};     ///< N per m/s, body axes
  Eigen::Vector3f quadratic_drag{0.01f, 0.01f, 0.02f};  ///< N per (m/s)^2, body axes
  // Controller gains (lee_velocity_control), as accelerations per unit error. Tuned at kPhysicsDt:
  // a 1 m/s step reaches 90% in about 0.55 s with 1% overshoot, altitude holds to about 1 cm
  // through a 2.5 m/s step, and a yaw-rate step is followed within 1% of the command.
  float k_velocity = 3.0f;           ///< 1/s, horizontal velocity error to acceleration
  float k_altitude = 25.0f;          ///< 1/s^2, altitude error to vertical acceleration
  float k_altitude_damping = 10.0f;  ///< 1/s, vertical velocity to vertical acceleration
  float k_attitude = 200.0f;         ///< 1/s^2, roll / pitch error to angular acceleration
  float k_rate = 25.0f;              ///< 1/s, roll / pitch rate error to angular acceleration
  // Yaw is softer, as on real multirotors (rotor drag gives little yaw authority): the yaw-rate
  // loop is critically damped against the torque lag, and the heading hold is weak.
  float k_yaw = 6.0f;        ///< 1/s^2, heading error to yaw acceleration
  float k_yaw_rate = 12.0f;  ///< 1/s, yaw-rate error to yaw acceleration
};

/// Limits applied to every command before the controller sees it.
struct CommandLimits {
  float max_speed = 2.5f;     ///< m/s, horizontal
  float max_yaw_rate = 1.0f;  ///< rad/s

  /// The expert's cruise limits.
  static CommandLimits expert() { return {2.5f, 1.0f}; }
  /// The real-deployment preset: 1 m/s.
  static CommandLimits deployment() { return {1.0f, 1.0f}; }
};

/// One action: body-frame horizontal velocity (m/s) and yaw rate (rad/s), a = [vx, vy, yaw_rate].
struct Command {
  float vx = 0.f;
  float vy = 0.f;
  float yaw_rate = 0.f;
};

/// `command` within `limits`: non-finite parts become 0, the speed is scaled down to max_speed by
/// its norm, the yaw rate clamped. What Quadrotor::set_command and remote vehicles apply.
Command limit_command(const Command& command, const CommandLimits& limits);

struct State {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();               ///< world, m
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();  ///< world from body (FLU)
  Eigen::Vector3f velocity = Eigen::Vector3f::Zero();               ///< world, m/s
  Eigen::Vector3f angular_velocity = Eigen::Vector3f::Zero();       ///< body, rad/s
  float thrust = 0.f;  ///< current collective thrust, N

  Eigen::Vector3f body_velocity() const { return orientation.conjugate() * velocity; }
  /// Heading: the angle of the body x axis in the world xy plane, radians.
  float yaw() const;
  /// The heading commands are given in: the yaw left once the body is levelled by its smallest
  /// rotation. Equal to yaw() when level.
  float heading() const;
};

class Quadrotor {
 public:
  explicit Quadrotor(const QuadrotorParams& params = {},
                     const CommandLimits& limits = CommandLimits::expert());
  ~Quadrotor();
  Quadrotor(const Quadrotor&) = delete;
  Quadrotor& operator=(const Quadrotor&) = delete;

  /// Places the drone at rest, level, hovering at `position`, heading `yaw`; the altitude hold
  /// target becomes position.z(). Clears the command.
  void reset(const Eigen::Vector3f& position, float yaw);
  /// Clamps to the limits (speed by norm, yaw rate by magnitude) and holds it until the next one.
  void set_command(const Command& command);
  /// Advances one physics step (kPhysicsDt).
  void step();

  State state() const;
  const Command& command() const { return command_; }
  const QuadrotorParams& params() const { return params_; }
  const CommandLimits& limits() const { return limits_; }
  void set_limits(const CommandLimits& limits) { limits_ = limits; }
  float hold_altitude() const { return hold_z_; }

 private:
  struct Body;  // the Bullet objects
  QuadrotorParams params_;
  CommandLimits limits_;
  Command command_;
  float hold_z_ = 0.f;
  float yaw_target_ = 0.f;
  float thrust_ = 0.f;
  Eigen::Vector3f torque_ = Eigen::Vector3f::Zero();
  std::unique_ptr<Body> body_;
};

}  // namespace skytopia::physics
