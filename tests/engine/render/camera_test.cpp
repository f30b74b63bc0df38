#include "engine/render/camera.h"

#include <gtest/gtest.h>

#include <cmath>

namespace skytopia::render {
namespace {

constexpr float kPi = static_cast<float>(M_PI);

TEST(Intrinsics, FromFieldOfView) {
  const Intrinsics k = Intrinsics::from_fov(90.f, 256, 128);
  EXPECT_NEAR(k.fx, 128.f, 1e-3f);  // tan(45 deg) = 1
  EXPECT_FLOAT_EQ(k.fy, k.fx);
  EXPECT_FLOAT_EQ(k.cx, 127.5f);
  EXPECT_FLOAT_EQ(k.cy, 63.5f);
  EXPECT_NEAR(k.tan_half_fov_x(), 1.f, 1e-5f);
  const Intrinsics d = Intrinsics::from_fov(kDefaultFovDeg, kDefaultSize, kDefaultSize);
  EXPECT_NEAR(d.tan_half_fov_x(), std::tan(0.5f * 82.6f * kPi / 180.f), 1e-5f);
}

TEST(Camera, LevelBodyLooksAlongItsNose) {
  const Intrinsics k = Intrinsics::from_fov(90.f, 101, 101);
  const Camera cam = Camera::from_body(k, {1, 2, 1.5f}, orientation_from_ypr(0, 0, 0), {});
  // A point straight ahead lands on the principal point, at its distance as depth.
  const Eigen::Vector3f ahead = cam.to_camera({6, 2, 1.5f});
  EXPECT_NEAR(ahead.z(), 5.f, 1e-5f);
  EXPECT_TRUE(cam.project(ahead).isApprox(Eigen::Vector2f(50, 50)));
  // Left of the nose (body +y) is image left; above (world +z) is image up.
  EXPECT_LT(cam.project(cam.to_camera({6, 3, 1.5f})).x(), 50.f);
  EXPECT_LT(cam.project(cam.to_camera({6, 2, 2.5f})).y(), 50.f);
  EXPECT_TRUE(cam.ray(50, 50).isApprox(Eigen::Vector3f::UnitX(), 1e-5f));
}

TEST(Camera, YawTurnsTheView) {
  const Camera cam = Camera::from_body(Intrinsics::from_fov(90.f, 64, 64), Eigen::Vector3f::Zero(),
                                       orientation_from_ypr(kPi / 2, 0, 0), {});
  EXPECT_TRUE(cam.ray(31.5f, 31.5f).isApprox(Eigen::Vector3f::UnitY(), 1e-5f));
}

TEST(Camera, TiltMovesTheHorizonByTheExpectedPixels) {
  const Intrinsics k = Intrinsics::from_fov(kDefaultFovDeg, 256, 256);
  const float pitch = 0.2f;  // nose down, as when the drone accelerates forward
  const Camera cam = Camera::from_body(k, {0, 0, 1}, orientation_from_ypr(0, pitch, 0), {});
  // A point on the horizon (far ahead at camera height) rises by fy * tan(pitch).
  const Eigen::Vector2f horizon = cam.project(cam.to_camera({1e5f, 0, 1}));
  EXPECT_NEAR(horizon.y(), k.cy - k.fy * std::tan(pitch), 0.05f);
  EXPECT_NEAR(horizon.x(), k.cx, 1e-3f);
  // Rolling right (positive roll about the nose) tilts the horizon: its left end drops in the
  // image.
  const Camera rolled = Camera::from_body(k, {0, 0, 1}, orientation_from_ypr(0, 0, 0.1f), {});
  const Eigen::Vector2f left = rolled.project(rolled.to_camera({1e5f, 3e4f, 1}));
  const Eigen::Vector2f right = rolled.project(rolled.to_camera({1e5f, -3e4f, 1}));
  EXPECT_GT(left.y(), right.y());
}

TEST(Camera, MountOffsetAndPitch) {
  CameraMount mount;
  mount.offset = {0.05f, 0, 0.02f};
  mount.pitch = 0.3f;
  const Camera cam = Camera::from_body(Intrinsics::from_fov(90.f, 64, 64), {1, 1, 1},
                                       orientation_from_ypr(kPi / 2, 0, 0), mount);
  EXPECT_TRUE(cam.position().isApprox(Eigen::Vector3f(1, 1.05f, 1.02f), 1e-5f));
  const Eigen::Vector3f axis = cam.ray(31.5f, 31.5f);
  EXPECT_NEAR(axis.z(), -std::sin(0.3f), 1e-5f);  // looks down by the mount pitch
  EXPECT_NEAR(axis.y(), std::cos(0.3f), 1e-5f);
}

}  // namespace
}  // namespace skytopia::render
