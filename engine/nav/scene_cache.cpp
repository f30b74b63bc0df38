#include "engine/nav/scene_cache.h"

#include <algorithm>

#include "engine/core/error.h"
#include "engine/scene/scene_generator.h"

namespace skytopia::nav {

CachedScene::CachedScene(scene::Scene s, const SceneCacheOptions& options)
    : scene(std::move(s)), options_(options) {}

const OccupancyGrid& CachedScene::grid() {
  std::call_once(grid_made_, [this] {
    const scene::SceneSpec& spec = scene.spec;
    grid_ = OccupancyGrid::from_sdf(scene.sdf, spec.bounds, spec.flight_z_min, spec.flight_z_max,
                                    kDefaultInflation);
  });
  return grid_;
}

render::Renderer& CachedScene::renderer() {
  std::call_once(renderer_made_, [this] {
    renderer_ = render::make_renderer(options_.backend, options_.threads);
    renderer_->set_cloud(scene.gaussians, scene.spec.transform);
  });
  return *renderer_;
}

SceneCache::SceneCache(SceneCacheOptions options) : options_(options) {
  if (options_.capacity < 1) throw core::InternalError("SceneCache: capacity must be at least 1");
}

std::shared_ptr<CachedScene> SceneCache::get(const std::string& id) {
  auto find = [&] {
    return std::find_if(scenes_.begin(), scenes_.end(),
                        [&](const auto& entry) { return entry.first == id; });
  };
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (const auto it = find(); it != scenes_.end()) {
      scenes_.splice(scenes_.begin(), scenes_, it);
      return it->second;
    }
  }
  // Loaded outside the lock, so that flights in other scenes go on meanwhile.
  std::shared_ptr<CachedScene> loaded;
  try {
    loaded = std::make_shared<CachedScene>(scene::load_scene(scene::scene_dir(id)), options_);
  } catch (const core::InputError& e) {
    throw core::InputError("scene '" + id + "'", std::string("unknown or unreadable: ") + e.what());
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (const auto it = find(); it != scenes_.end()) return it->second;  // another thread won
  scenes_.emplace_front(id, loaded);
  if (scenes_.size() > options_.capacity) scenes_.pop_back();
  return loaded;
}

bool SceneCache::has(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::any_of(scenes_.begin(), scenes_.end(),
                     [&](const auto& entry) { return entry.first == id; });
}

}  // namespace skytopia::nav
