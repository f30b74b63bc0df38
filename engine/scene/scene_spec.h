// scene.json: what a scene folder holds and how to place it in the world.
//
//   scene::SceneSpec spec = scene::read_scene_spec("~/.cache/skytopia/scenes/urban-07/scene.json");
//   float z = 0.5f * (spec.flight_z_min + spec.flight_z_max);
//   Eigen::Vector3f w = spec.transform.apply(p_in_capture_frame);
//   scene::write_scene_spec(spec, "out/scene.json");
//
// gaussians.ply stays in the frame it was captured in (so view-dependent SH colour needs no
// rotation); `transform` takes it to the world frame (z up, metres). collision.ply and the SDF are
// in the world frame. Unknown keys are ignored, so newer files still open; missing or mistyped keys
// are errors.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "engine/scene/aabb.h"

namespace skytopia::scene {

/// world = scale * rotation * p + translation.
struct Transform {
  Eigen::Quaternionf rotation = Eigen::Quaternionf::Identity();
  Eigen::Vector3f translation = Eigen::Vector3f::Zero();
  float scale = 1.f;

  Eigen::Vector3f apply(const Eigen::Vector3f& p) const {
    return scale * (rotation * p) + translation;
  }
  bool is_identity() const {
    return rotation.coeffs() == Eigen::Quaternionf::Identity().coeffs() && translation.isZero() &&
           scale == 1.f;
  }
};

struct SceneSpec {
  static constexpr int kVersion = 1;
  std::string id;              ///< catalogue id (e.g. "urban-07") or the import's folder name
  std::string family;          ///< "indoor", "urban", "vegetation" or "capture"
  uint64_t seed = 0;           ///< generation seed; 0 for captures
  std::string split = "none";  ///< "train", "ood" or "none" (captures)
  std::string source;          ///< "procedural" or the path of the imported capture
  /// scene::kCatalogueVersion of the generator that made a catalogue scene; 0 for captures (and
  /// for scenes generated before catalogues had versions).
  int catalogue_version = 0;
  Aabb bounds;                ///< flight volume, world frame; leaving it is out of bounds
  float flight_z_min = 0.8f;  ///< flight altitude band, world z
  float flight_z_max = 2.0f;
  double navigable_area_m2 = 0.0;
  Transform transform;  ///< gaussians.ply frame to world
  size_t gaussian_count = 0;
  int sh_degree = 0;
  size_t triangle_count = 0;        ///< 0 when the scene has no collision mesh
  std::string sdf_source = "mesh";  ///< "mesh" or "gaussians"
  float sdf_voxel = 0.1f;
};

/// Parses scene.json text; `source` names the file in errors.
SceneSpec parse_scene_spec(const std::string& text, const std::string& source);
std::string format_scene_spec(const SceneSpec& spec);
SceneSpec read_scene_spec(const std::string& path);
/// Writes through a temporary file and a rename, so a crash never leaves a half-written scene.json.
void write_scene_spec(const SceneSpec& spec, const std::string& path);

}  // namespace skytopia::scene
