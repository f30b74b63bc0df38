// Scenes loaded once for the flights that use them, each with what a flight needs of it: the
// scene, its occupancy grid and a renderer that holds its cloud. Evaluation, the ground station,
// collection and the sim-node all load their scenes here.
//
//   nav::SceneCache cache({.backend = render::Backend::kAuto, .threads = 2, .capacity = 4});
//   std::shared_ptr<nav::CachedScene> s = cache.get("indoor-01");   // a catalogue id or a folder
//   nav::ExpertAgent expert(&s->scene.sdf, {}, &s->grid());
//   eval::EpisodeRunner runner(s->scene, &s->renderer(), options);
//
// The grid and the renderer are made on first use, so an agent that sees nothing never makes a
// renderer. The cache holds at most `capacity` scenes and drops the one used longest ago to load
// another; whoever still holds a dropped scene keeps it alive. get() may be called from several
// threads; two flights that render one scene at once take its `rendering` lock.
#pragma once

#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "engine/nav/occupancy_grid.h"
#include "engine/render/renderer.h"
#include "engine/scene/scene_folder.h"

namespace skytopia::nav {

struct SceneCacheOptions {
  render::Backend backend = render::Backend::kAuto;
  int threads = 0;      ///< CPU renderer threads (0: all cores)
  size_t capacity = 4;  ///< scenes held at once (at least 1)
};

class CachedScene {
 public:
  CachedScene(scene::Scene scene, const SceneCacheOptions& options);
  CachedScene(const CachedScene&) = delete;
  CachedScene& operator=(const CachedScene&) = delete;

  const scene::Scene scene;
  /// The grid the sampler, the station and the expert plan on (kDefaultInflation).
  const OccupancyGrid& grid();
  /// A renderer holding the scene's cloud. Not safe for two flights at once: see `rendering`.
  render::Renderer& renderer();
  /// Held by a flight that renders the scene while other threads may fly it too.
  std::mutex rendering;

 private:
  SceneCacheOptions options_;
  std::once_flag grid_made_, renderer_made_;
  OccupancyGrid grid_;
  std::unique_ptr<render::Renderer> renderer_;
};

class SceneCache {
 public:
  explicit SceneCache(SceneCacheOptions options = {});
  /// The scene, loaded on first use (a catalogue scene not yet on disk is generated first).
  /// Throws core::InputError naming the scene when it is unknown or unreadable.
  std::shared_ptr<CachedScene> get(const std::string& id);
  /// Whether `id` is loaded now.
  bool has(const std::string& id) const;

 private:
  SceneCacheOptions options_;
  mutable std::mutex mutex_;
  std::list<std::pair<std::string, std::shared_ptr<CachedScene>>> scenes_;  // last used first
};

}  // namespace skytopia::nav
