// Turns a 3DGS capture from another tool (INRIA .ply or antimatter15 .splat, plus an optional mesh)
// into a scene folder.
//
//   scene::ImportOptions opt;
//   opt.up = "-y";                 // COLMAP/INRIA captures are usually y-down
//   opt.mesh_path = "mesh.obj";    // without one, collision comes from the Gaussians' density
//   scene::Scene s = scene::import_capture("point_cloud.ply", opt);
//   scene::save_scene(s, "scenes/garden");
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "engine/scene/gaussian_cloud.h"
#include "engine/scene/scene_folder.h"

namespace skytopia::scene {

inline constexpr float kAutoScaleMin = 1.f, kAutoScaleMax = 200.f, kAutoScaleTarget = 30.f;

struct ImportOptions {
  std::string mesh_path;  ///< optional collision mesh (.obj or .ply) in the capture's frame
  std::string up = "-y";  ///< the capture axis that points up: x, y, z with an optional sign
  /// Capture units to metres. 0 means automatic: 1 when the capture's robust extent is a plausible
  /// size in metres (kAutoScaleMin..kAutoScaleMax), otherwise the scale that makes its largest
  /// horizontal extent kAutoScaleTarget (COLMAP reconstructions have no metric scale).
  float scale = 0.f;
  std::string id;  ///< scene id; defaults to the capture's file stem
  int threads = 2;
};

/// Reads the capture (and mesh), places it in the world frame (up axis to +z, floor at z = 0,
/// centred in x and y), estimates bounds and the flight band from the Gaussians, and builds the
/// SDF. The chosen scale is spec.transform.scale.
Scene import_capture(const std::string& capture_path, const ImportOptions& options);

/// Rotation taking the named capture axis ("+x", "-y", "z", ...) to world +z. Throws
/// core::InputError for anything else.
Eigen::Quaternionf up_axis_rotation(const std::string& up);

/// The cloud with positions, scales and rotations taken through `transform`. SH coefficients are
/// left as they are (fine for occupancy; the renderer moves the camera instead of the scene).
GaussianCloud transform_cloud(const GaussianCloud& cloud, const Transform& transform);

}  // namespace skytopia::scene
