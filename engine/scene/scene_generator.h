// Catalogue scenes on disk: generated from their seed on first use, then read from the cache.
//
//   const scene::CatalogueEntry* e = scene::find_scene("indoor-01");
//   std::string dir = scene::ensure_scene(*e, scene::default_cache_dir());  // generates if needed
//   scene::Scene s = scene::load_scene(dir);
//   scene::Scene t = scene::load_scene(scene::scene_dir("urban-03"));   // an id or a folder
#pragma once

#include <string>

#include "engine/scene/catalogue.h"
#include "engine/scene/scene_folder.h"

namespace skytopia::scene {

/// Tag stored as the spec's source; bump it when generation changes, so stale caches regenerate.
inline constexpr const char* kProceduralSource = "procedural/1";

/// Plans the layout, samples its Gaussians and builds the SDF: the same bytes for the same entry.
Scene generate_scene(const CatalogueEntry& entry, int threads = 2);

/// True when `cache_dir` holds a complete scene of `entry` from the same seed, generator and
/// catalogue version.
bool is_cached(const CatalogueEntry& entry, const std::string& cache_dir);

/// Throws core::InputError naming the folder when `cache_dir` holds `entry` from a newer catalogue
/// than this build makes: another build's cache is left as it is, never overwritten.
void refuse_newer_cache(const CatalogueEntry& entry, const std::string& cache_dir);

/// The folder of `entry` under `cache_dir`. Generates and saves it first unless a complete scene
/// from the same seed, generator and catalogue version is already there (or always, with
/// `force`). A scene of an older version is regenerated; one of a newer version (another build's
/// cache) throws core::InputError naming the folder, and nothing is overwritten.
std::string ensure_scene(const CatalogueEntry& entry, const std::string& cache_dir,
                         bool force = false);

/// A scene folder as given, or the cache folder of a catalogue id (ensure_scene in
/// default_cache_dir(), saying so on stderr when it generates). Throws core::InputError naming
/// `target` when it is neither.
std::string scene_dir(const std::string& target);

}  // namespace skytopia::scene
