// The drone's camera: pinhole intrinsics from a field of view, and a pose that follows the body.
//
//   render::Intrinsics k = render::Intrinsics::from_fov(82.6f, 256, 256);   // the default camera
//   Eigen::Quaternionf body = render::orientation_from_ypr(yaw, pitch, roll);
//   render::Camera cam = render::Camera::from_body(k, position, body, render::CameraMount{});
//   Eigen::Vector2f px = cam.project(cam.to_camera(world_point));
//
// Frames (DESIGN.md): world right-handed z up; body FLU (x forward, y left, z up); camera OpenCV
// (x right, y down, z forward). The camera is rigidly mounted, so it tilts when the body pitches or
// rolls. Pixel centres sit at integer coordinates and the principal point at ((W-1)/2, (H-1)/2), as
// in the INRIA rasterizer.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace skytopia::render {

/// The physical Tello's field of view, degrees; taken as the horizontal one.
inline constexpr float kDefaultFovDeg = 82.6f;
inline constexpr int kDefaultSize = 256;

struct Intrinsics {
  int width = kDefaultSize;
  int height = kDefaultSize;
  float fx = 0.f, fy = 0.f;  ///< focal lengths, pixels
  float cx = 0.f, cy = 0.f;  ///< principal point, pixels

  /// Square pixels with horizontal field of view `hfov_deg` (0 < hfov < 180).
  static Intrinsics from_fov(float hfov_deg, int width, int height);
  /// tan of half the horizontal and vertical fields of view.
  float tan_half_fov_x() const { return 0.5f * static_cast<float>(width) / fx; }
  float tan_half_fov_y() const { return 0.5f * static_cast<float>(height) / fy; }
};

/// Where the camera sits on the body.
struct CameraMount {
  Eigen::Vector3f offset = Eigen::Vector3f::Zero();  ///< camera centre in the body frame, metres
  float pitch = 0.f;  ///< downward tilt about the body's y axis, radians (positive looks down)
};

/// Body orientation from yaw (about world z), pitch (about the new y, positive noses down) and roll
/// (about the new x), applied in that order: R = Rz(yaw) * Ry(pitch) * Rx(roll).
Eigen::Quaternionf orientation_from_ypr(float yaw, float pitch, float roll);

class Camera {
 public:
  /// `world_from_camera` takes OpenCV camera coordinates to the world.
  Camera(const Intrinsics& intrinsics, const Eigen::Isometry3f& world_from_camera);

  /// The camera of a body at `position` with orientation `world_from_body` (FLU).
  static Camera from_body(const Intrinsics& intrinsics, const Eigen::Vector3f& position,
                          const Eigen::Quaternionf& world_from_body, const CameraMount& mount);

  const Intrinsics& intrinsics() const { return k_; }
  const Eigen::Isometry3f& world_from_camera() const { return world_from_camera_; }
  const Eigen::Isometry3f& camera_from_world() const { return camera_from_world_; }
  Eigen::Vector3f position() const { return world_from_camera_.translation(); }

  Eigen::Vector3f to_camera(const Eigen::Vector3f& world) const {
    return camera_from_world_ * world;
  }
  /// Pixel coordinates of a camera-frame point with z > 0.
  Eigen::Vector2f project(const Eigen::Vector3f& camera_point) const {
    return {k_.fx * camera_point.x() / camera_point.z() + k_.cx,
            k_.fy * camera_point.y() / camera_point.z() + k_.cy};
  }
  /// Unit direction, in the world frame, of the ray through pixel (u, v).
  Eigen::Vector3f ray(float u, float v) const;

 private:
  Intrinsics k_;
  Eigen::Isometry3f world_from_camera_;
  Eigen::Isometry3f camera_from_world_;
};

}  // namespace skytopia::render
