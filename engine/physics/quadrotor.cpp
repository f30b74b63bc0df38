#include "engine/physics/quadrotor.h"

#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>

#include <algorithm>
#include <cmath>

namespace skytopia::physics {
namespace {

// The desired specific force never points below this fraction of g upwards, so the desired body
// z axis stays in the upper hemisphere however far above the hold altitude the drone is.
constexpr float kMinLiftFraction = 0.2f;

// How far the heading target may lead or trail the actual heading, rad. A target that integrated
// the command freely would run ahead while the yaw rate spins up, and the drone would then have
// to exceed the commanded rate to catch up with it; the leash bounds that excess to
// k_yaw * kYawLeash / k_yaw_rate while still holding the heading against small disturbances.
constexpr float kYawLeash = 0.02f;

constexpr float kTwoPi = 6.28318530717958647692f;

btVector3 to_bt(const Eigen::Vector3f& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3f to_eigen(const btVector3& v) { return Eigen::Vector3f(v.x(), v.y(), v.z()); }

Eigen::Matrix3f to_eigen(const btMatrix3x3& m) {
  Eigen::Matrix3f r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = m[i][j];
  }
  return r;
}

btMatrix3x3 to_bt(const Eigen::Matrix3f& r) {
  return btMatrix3x3(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1),
                     r(2, 2));
}

// Aerodynamic drag in body axes for the body-frame velocity vb, N.
Eigen::Vector3f drag(const QuadrotorParams& p, const Eigen::Vector3f& vb) {
  return -(p.linear_drag + p.quadratic_drag.cwiseProduct(vb.cwiseAbs())).cwiseProduct(vb);
}

// The smallest rotation that takes world z to the unit vector b (b.z() > -1), Rodrigues' formula
// about e3 x b in closed form. Attitudes are split as R = tilt_from_level(b3) * Rz(heading): the
// heading is then the yaw the body has once it is levelled without turning.
Eigen::Matrix3f tilt_from_level(const Eigen::Vector3f& b) {
  const float k = 1.f / std::max(1.f + b.z(), 1e-6f);
  Eigen::Matrix3f t;
  t << 1.f - b.x() * b.x() * k, -b.x() * b.y() * k, b.x(),  //
      -b.x() * b.y() * k, 1.f - b.y() * b.y() * k, b.y(),   //
      -b.x(), -b.y(), b.z();
  return t;
}

// The heading of attitude r as a unit vector in the world xy plane: the direction of the body x
// axis once the body is levelled by its smallest rotation.
Eigen::Vector2f heading_of(const Eigen::Matrix3f& r) {
  const Eigen::Matrix3f level = tilt_from_level(r.col(2));
  return Eigen::Vector2f(level.col(0).dot(r.col(0)), level.col(1).dot(r.col(0))).normalized();
}

float finite_or_zero(float x) { return std::isfinite(x) ? x : 0.f; }

// Exact discretisation of a first-order lag with time constant tau over one physics step.
float lag_alpha(float tau) { return tau > 0.f ? 1.f - std::exp(-kPhysicsDt / tau) : 1.f; }

}  // namespace

float State::yaw() const {
  const Eigen::Vector3f x = orientation * Eigen::Vector3f::UnitX();
  return std::atan2(x.y(), x.x());
}

float State::heading() const {
  const Eigen::Vector2f h = heading_of(orientation.toRotationMatrix());
  return std::atan2(h.y(), h.x());
}

// The body is integrated with btRigidBody's own semi-implicit Euler step (velocities first, then
// the transform from the new velocities, as btDiscreteDynamicsWorld does) without a world: a
// world adds broadphase, solver and island bookkeeping that a single free body never needs, and
// is several times slower.
struct Quadrotor::Body {
  btSphereShape shape;
  btRigidBody rigid;
  float thrust_alpha;
  float torque_alpha;

  explicit Body(const QuadrotorParams& p)
      : shape(p.radius),
        rigid(btRigidBody::btRigidBodyConstructionInfo(p.mass, nullptr, &shape, to_bt(p.inertia))),
        thrust_alpha(lag_alpha(p.thrust_time_constant)),
        torque_alpha(lag_alpha(p.torque_time_constant)) {
    rigid.setDamping(0.f, 0.f);
    rigid.setGravity(btVector3(0.f, 0.f, 0.f));  // gravity is part of the applied force
    rigid.setSleepingThresholds(0.f, 0.f);
  }
};

Quadrotor::Quadrotor(const QuadrotorParams& params, const CommandLimits& limits)
    : params_(params), limits_(limits), body_(std::make_unique<Body>(params)) {
  reset(Eigen::Vector3f::Zero(), 0.f);
}

Quadrotor::~Quadrotor() = default;

void Quadrotor::reset(const Eigen::Vector3f& position, float yaw) {
  const Eigen::Matrix3f r = Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  btRigidBody& rb = body_->rigid;
  rb.clearForces();
  rb.setLinearVelocity(btVector3(0.f, 0.f, 0.f));
  rb.setAngularVelocity(btVector3(0.f, 0.f, 0.f));
  rb.setCenterOfMassTransform(btTransform(to_bt(r), to_bt(position)));
  command_ = {};
  hold_z_ = position.z();
  yaw_target_ = yaw;
  thrust_ = params_.mass * kGravity;  // hovering already: the motors are spun up
  torque_.setZero();
}

Command limit_command(const Command& command, const CommandLimits& limits) {
  Command c{finite_or_zero(command.vx), finite_or_zero(command.vy),
            finite_or_zero(command.yaw_rate)};
  const float speed = std::hypot(c.vx, c.vy);
  if (speed > limits.max_speed) {
    const float s = limits.max_speed / speed;
    c.vx *= s;
    c.vy *= s;
  }
  c.yaw_rate = std::clamp(c.yaw_rate, -limits.max_yaw_rate, limits.max_yaw_rate);
  return c;
}

void Quadrotor::set_command(const Command& command) { command_ = limit_command(command, limits_); }

void Quadrotor::step() {
  const QuadrotorParams& p = params_;
  btRigidBody& rb = body_->rigid;
  const btTransform& tr = rb.getCenterOfMassTransform();
  const Eigen::Matrix3f r = to_eigen(tr.getBasis());
  const Eigen::Vector3f pos = to_eigen(tr.getOrigin());
  const Eigen::Vector3f vel = to_eigen(rb.getLinearVelocity());
  const Eigen::Vector3f omega = r.transpose() * to_eigen(rb.getAngularVelocity());  // body
  const Eigen::Vector3f b3 = r.col(2);

  // The command lives in the heading frame (yaw only), so tilting does not change its meaning.
  // The heading is the yaw left once the body is levelled by its smallest rotation, not the
  // azimuth of the body x axis (State::yaw()): under a diagonal tilt of max_tilt the x axis swings
  // by ~0.2 rad while the heading stays put. The two agree when level.
  const Eigen::Vector2f heading = heading_of(r);
  const Eigen::Vector2f v_des(heading.x() * command_.vx - heading.y() * command_.vy,
                              heading.y() * command_.vx + heading.x() * command_.vy);

  // Desired specific force (acceleration plus gravity compensation): velocity tracking in the
  // plane, altitude hold on z, plus the drag the model expects at the commanded velocity so that
  // a proportional loop still reaches it.
  const Eigen::Vector3f drag_ff =
      r * drag(p, r.transpose() * Eigen::Vector3f(v_des.x(), v_des.y(), 0.f));
  Eigen::Vector3f f = -drag_ff / p.mass;
  f.head<2>() += p.k_velocity * (v_des - vel.head<2>());
  f.z() += p.k_altitude * (hold_z_ - pos.z()) - p.k_altitude_damping * vel.z() + kGravity;
  f.z() = std::max(f.z(), kMinLiftFraction * kGravity);
  // Altitude has priority: the tilt limit and the thrust limit both give up horizontal force.
  const float max_force = p.max_thrust_to_weight * kGravity;
  f.z() = std::min(f.z(), max_force);
  float max_horizontal = f.z() * std::tan(p.max_tilt);
  max_horizontal = std::min(max_horizontal, std::sqrt(max_force * max_force - f.z() * f.z()));
  const float horizontal = f.head<2>().norm();
  if (horizontal > max_horizontal) f.head<2>() *= max_horizontal / horizontal;

  const float thrust_sp = std::clamp(p.mass * f.dot(b3), 0.f, p.mass * max_force);

  // Desired attitude: the force direction with the heading target. Lee et al. build it from the
  // projection of b1c = (cos yaw, sin yaw, 0); that frame differs from the smallest tilt by a
  // twist about b3 of up to ~0.1 rad at max_tilt, which the soft yaw loop would have to follow
  // and lag behind, swinging the heading (and with it the command) whenever the drone tilts
  // diagonally. Composing the heading with the smallest tilt leaves tilting free of yaw.
  const float yaw = std::atan2(heading.y(), heading.x());
  yaw_target_ = yaw + std::clamp(std::remainder(yaw_target_ - yaw, kTwoPi), -kYawLeash, kYawLeash);
  const Eigen::Matrix3f rd =
      tilt_from_level(f.normalized()) *
      Eigen::AngleAxisf(yaw_target_, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3f e = 0.5f * (rd.transpose() * r - r.transpose() * rd);
  const Eigen::Vector3f e_r(e(2, 1), e(0, 2), e(1, 0));
  // With R = tilt * Rz(heading), a heading rate at constant tilt is a rate about body z.
  const Eigen::Vector3f e_w = omega - Eigen::Vector3f(0.f, 0.f, command_.yaw_rate);
  const Eigen::Vector3f jw = p.inertia.cwiseProduct(omega);
  const Eigen::Vector3f torque_sp =
      p.inertia.cwiseProduct(
          -Eigen::Vector3f(p.k_attitude, p.k_attitude, p.k_yaw).cwiseProduct(e_r) -
          Eigen::Vector3f(p.k_rate, p.k_rate, p.k_yaw_rate).cwiseProduct(e_w)) +
      omega.cross(jw);

  thrust_ += body_->thrust_alpha * (thrust_sp - thrust_);
  torque_ += body_->torque_alpha * (torque_sp - torque_);

  const Eigen::Vector3f force = thrust_ * b3 + r * drag(p, r.transpose() * vel) -
                                Eigen::Vector3f(0.f, 0.f, p.mass * kGravity);

  // Euler's equations carry -w x Jw; Bullet's implicit gyroscopic step supplies it, as its
  // solver would, and is taken from the start-of-step rate.
  const btVector3 gyro = rb.computeGyroscopicImpulseImplicit_Body(kPhysicsDt);
  rb.applyCentralForce(to_bt(force));
  rb.applyTorque(to_bt(Eigen::Vector3f(r * torque_)));
  rb.integrateVelocities(kPhysicsDt);
  rb.setAngularVelocity(rb.getAngularVelocity() + gyro);
  btTransform next;
  rb.predictIntegratedTransform(kPhysicsDt, next);
  rb.proceedToTransform(next);
  rb.clearForces();

  yaw_target_ = std::remainder(yaw_target_ + command_.yaw_rate * kPhysicsDt, kTwoPi);
}

State Quadrotor::state() const {
  const btRigidBody& rb = body_->rigid;
  const btTransform& tr = rb.getCenterOfMassTransform();
  const Eigen::Matrix3f r = to_eigen(tr.getBasis());
  State s;
  s.position = to_eigen(tr.getOrigin());
  s.orientation = Eigen::Quaternionf(r).normalized();
  s.velocity = to_eigen(rb.getLinearVelocity());
  s.angular_velocity = r.transpose() * to_eigen(rb.getAngularVelocity());
  s.thrust = thrust_;
  return s;
}

}  // namespace skytopia::physics
