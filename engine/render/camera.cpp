#include "engine/render/camera.h"

#include <cmath>

#include "engine/core/error.h"

namespace skytopia::render {

namespace {

// Columns: the OpenCV camera axes (right, down, forward) written in the FLU body frame.
Eigen::Matrix3f body_from_opencv() {
  Eigen::Matrix3f r;
  r << 0.f, 0.f, 1.f,  //
      -1.f, 0.f, 0.f,  //
      0.f, -1.f, 0.f;
  return r;
}

}  // namespace

Intrinsics Intrinsics::from_fov(float hfov_deg, int width, int height) {
  SKY_DEMAND(width > 0 && height > 0);
  SKY_DEMAND(hfov_deg > 0.f && hfov_deg < 180.f);
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fx = 0.5f * static_cast<float>(width) /
         std::tan(0.5f * hfov_deg * static_cast<float>(M_PI) / 180.f);
  k.fy = k.fx;
  k.cx = 0.5f * static_cast<float>(width - 1);
  k.cy = 0.5f * static_cast<float>(height - 1);
  return k;
}

Eigen::Quaternionf orientation_from_ypr(float yaw, float pitch, float roll) {
  return Eigen::Quaternionf(Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()) *
                            Eigen::AngleAxisf(pitch, Eigen::Vector3f::UnitY()) *
                            Eigen::AngleAxisf(roll, Eigen::Vector3f::UnitX()));
}

Camera::Camera(const Intrinsics& intrinsics, const Eigen::Isometry3f& world_from_camera)
    : k_(intrinsics),
      world_from_camera_(world_from_camera),
      camera_from_world_(world_from_camera.inverse()) {}

Camera Camera::from_body(const Intrinsics& intrinsics, const Eigen::Vector3f& position,
                         const Eigen::Quaternionf& world_from_body, const CameraMount& mount) {
  const Eigen::Matrix3f r_wb = world_from_body.normalized().toRotationMatrix();
  const Eigen::Matrix3f r_mount =
      Eigen::AngleAxisf(mount.pitch, Eigen::Vector3f::UnitY()).toRotationMatrix();
  Eigen::Isometry3f t = Eigen::Isometry3f::Identity();
  t.linear() = r_wb * r_mount * body_from_opencv();
  t.translation() = position + r_wb * mount.offset;
  return Camera(intrinsics, t);
}

Eigen::Vector3f Camera::ray(float u, float v) const {
  const Eigen::Vector3f d((u - k_.cx) / k_.fx, (v - k_.cy) / k_.fy, 1.f);
  return (world_from_camera_.linear() * d).normalized();
}

}  // namespace skytopia::render
