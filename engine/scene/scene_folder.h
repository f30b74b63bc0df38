// A scene on disk: a folder with scene.json, gaussians.ply, collision.ply (optional) and sdf.bin.
//
//   scene::Scene s = scene::load_scene(dir);              // everything
//   scene::Scene light = scene::load_scene(dir, scene::kSpecOnly | scene::kSdf);
//   scene::save_scene(s, "~/.cache/skytopia/scenes/indoor-01");
//   std::string cache = scene::default_cache_dir();     // $SKYTOPIA_CACHE_DIR or
//   ~/.cache/skytopia/scenes
#pragma once

#include <string>

#include "engine/scene/collision_mesh.h"
#include "engine/scene/gaussian_cloud.h"
#include "engine/scene/scene_spec.h"
#include "engine/scene/sdf.h"

namespace skytopia::scene {

inline constexpr const char* kSpecFile = "scene.json";
inline constexpr const char* kGaussiansFile = "gaussians.ply";
inline constexpr const char* kCollisionFile = "collision.ply";
inline constexpr const char* kSdfFile = "sdf.bin";

struct Scene {
  SceneSpec spec;
  GaussianCloud gaussians;  ///< in the capture frame; spec.transform takes it to the world
  CollisionMesh mesh;       ///< world frame; empty for captures without a mesh
  Sdf sdf;                  ///< world frame
};

/// What load_scene reads, as flags.
enum ScenePart : unsigned { kSpecOnly = 0, kGaussians = 1, kMesh = 2, kSdf = 4, kAll = 7 };

/// Reads a scene folder. Throws core::InputError naming the file that is missing or bad, and when a
/// file disagrees with scene.json (for example a Gaussian count that does not match).
Scene load_scene(const std::string& dir, unsigned parts = kAll);

/// Writes every part into a sibling temporary folder, then swaps it into place, so an existing
/// scene is replaced only by a complete one and an interrupted write leaves the old one intact.
void save_scene(const Scene& scene, const std::string& dir);

/// True when `dir` holds a scene.json.
bool is_scene_folder(const std::string& dir);

/// Where generated scenes are cached: $SKYTOPIA_CACHE_DIR if set, else
/// $XDG_CACHE_HOME/skytopia/scenes, else ~/.cache/skytopia/scenes.
std::string default_cache_dir();

}  // namespace skytopia::scene
