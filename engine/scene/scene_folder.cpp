#include "engine/scene/scene_folder.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "engine/core/error.h"
#include "engine/scene/gaussian_ply.h"
#include "engine/scene/mesh_io.h"

namespace skytopia::scene {

namespace fs = std::filesystem;

bool is_scene_folder(const std::string& dir) {
  return fs::is_regular_file(fs::path(dir) / kSpecFile);
}

Scene load_scene(const std::string& dir, unsigned parts) {
  const fs::path root(dir);
  if (!fs::is_directory(root))
    throw core::InputError(dir, "not a scene folder (no such directory)");
  if (!is_scene_folder(dir)) throw core::InputError(dir, "not a scene folder (no scene.json)");
  Scene s;
  s.spec = read_scene_spec((root / kSpecFile).string());
  if (parts & kGaussians) {
    const std::string path = (root / kGaussiansFile).string();
    s.gaussians = read_gaussian_ply(path);
    if (s.gaussians.size() != s.spec.gaussian_count)
      throw core::InputError(path, "holds " + std::to_string(s.gaussians.size()) +
                                       " Gaussians but scene.json says " +
                                       std::to_string(s.spec.gaussian_count));
  }
  if ((parts & kMesh) && s.spec.triangle_count > 0) {
    const std::string path = (root / kCollisionFile).string();
    s.mesh = read_mesh(path);
    if (s.mesh.triangle_count() != s.spec.triangle_count)
      throw core::InputError(path, "holds " + std::to_string(s.mesh.triangle_count()) +
                                       " triangles but scene.json says " +
                                       std::to_string(s.spec.triangle_count));
  }
  if (parts & kSdf) s.sdf = Sdf::load((root / kSdfFile).string());
  return s;
}

void save_scene(const Scene& s, const std::string& dir) {
  SKY_DEMAND(s.gaussians.size() == s.spec.gaussian_count);
  SKY_DEMAND(s.mesh.triangle_count() == s.spec.triangle_count);
  SKY_DEMAND(!s.sdf.empty());
  const fs::path target = fs::absolute(fs::path(dir)).lexically_normal();
  const fs::path parent = target.parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw core::InputError(parent.string(), "cannot create folder: " + ec.message());
  const std::string tag = "." + std::to_string(::getpid());
  const fs::path partial = parent / (target.filename().string() + ".partial" + tag);
  const fs::path old = parent / (target.filename().string() + ".old" + tag);
  fs::remove_all(partial);
  fs::create_directory(partial, ec);
  if (ec) throw core::InputError(partial.string(), "cannot create folder: " + ec.message());
  try {
    write_gaussian_ply(s.gaussians, (partial / kGaussiansFile).string());
    if (s.mesh.triangle_count() > 0) write_mesh(s.mesh, (partial / kCollisionFile).string());
    s.sdf.save((partial / kSdfFile).string());
    write_scene_spec(s.spec, (partial / kSpecFile).string());
  } catch (...) {
    fs::remove_all(partial, ec);  // the old scene, if any, was never touched
    throw;
  }

  const bool replacing = fs::exists(target);
  if (replacing) fs::rename(target, old);
  fs::rename(partial, target);
  if (replacing) fs::remove_all(old);
}

std::string default_cache_dir() {
  if (const char* d = std::getenv("SKYTOPIA_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
    return (fs::path(x) / "skytopia" / "scenes").string();
  if (const char* h = std::getenv("HOME"); h && *h)
    return (fs::path(h) / ".cache" / "skytopia" / "scenes").string();
  return (fs::temp_directory_path() / "skytopia" / "scenes").string();
}

}  // namespace skytopia::scene
