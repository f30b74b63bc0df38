#include "server/scene_args.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "engine/core/error.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/scene_folder.h"
#include "engine/scene/scene_generator.h"

namespace skytopia::server {

namespace fs = std::filesystem;

// A scene folder, or a catalogue id (generated into the cache on first use).
std::string scene_dir(const std::string& target) {
  if (fs::is_directory(target)) return target;
  if (const scene::CatalogueEntry* e = scene::find_scene(target)) {
    // Missing, damaged or of an older catalogue version: generated.
    if (!scene::is_cached(*e, scene::default_cache_dir())) {
      scene::refuse_newer_cache(*e, scene::default_cache_dir());
      std::fprintf(stderr, "generating %s first\n", e->id.c_str());
    }
    return scene::ensure_scene(*e, scene::default_cache_dir());
  }
  throw core::InputError(target, "not a scene folder or a catalogue scene id");
}

std::vector<float> parse_numbers(const std::string& text, const std::string& input) {
  std::vector<float> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    size_t used = 0;
    float v = 0.f;
    try {
      v = std::stof(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(v)) {
      throw core::InputError(input, "'" + item + "' is not a number");
    }
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace skytopia::server
