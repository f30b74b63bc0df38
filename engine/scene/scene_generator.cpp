#include "engine/scene/scene_generator.h"

#include <cstdio>
#include <filesystem>

#include "engine/core/error.h"
#include "engine/scene/procedural/procedural.h"
#include "engine/scene/sdf_builder.h"

namespace skytopia::scene {

Scene generate_scene(const CatalogueEntry& entry, int threads) {
  procedural::ScenePlan plan = procedural::plan_scene(entry.family, entry.seed);
  Scene s;
  SdfOptions options;
  options.threads = threads;
  s.sdf = sdf_from_mesh(plan.mesh, sdf_region(plan.bounds, plan.flight_z_max), options);
  s.gaussians = procedural::sample_gaussians(plan, &s.sdf);  // the SDF gives ambient occlusion
  s.gaussians.append(procedural::sky_of(plan));
  s.mesh = std::move(plan.mesh);

  SceneSpec& spec = s.spec;
  spec.id = entry.id;
  spec.family = std::string(family_name(entry.family));
  spec.seed = entry.seed;
  spec.split = std::string(split_name(entry.split));
  spec.source = kProceduralSource;
  spec.catalogue_version = kCatalogueVersion;
  spec.bounds = plan.bounds;
  spec.flight_z_min = plan.flight_z_min;
  spec.flight_z_max = plan.flight_z_max;
  spec.navigable_area_m2 = plan.navigable_area_m2;
  spec.gaussian_count = s.gaussians.size();
  spec.sh_degree = s.gaussians.sh_degree;
  spec.triangle_count = s.mesh.triangle_count();
  spec.sdf_source = "mesh";
  spec.sdf_voxel = s.sdf.voxel();
  return s;
}

bool is_cached(const CatalogueEntry& entry, const std::string& cache_dir) {
  const std::filesystem::path dir = std::filesystem::path(cache_dir) / entry.id;
  if (!is_scene_folder(dir.string())) return false;
  try {
    const SceneSpec spec = read_scene_spec((dir / kSpecFile).string());
    return std::filesystem::is_regular_file(dir / kSdfFile) &&
           std::filesystem::is_regular_file(dir / kGaussiansFile) && spec.seed == entry.seed &&
           spec.source == kProceduralSource && spec.catalogue_version == kCatalogueVersion;
  } catch (const core::InputError&) {
    return false;  // a damaged cache entry is regenerated: the catalogue is the source of truth
  }
}

void refuse_newer_cache(const CatalogueEntry& entry, const std::string& cache_dir) {
  const std::filesystem::path dir = std::filesystem::path(cache_dir) / entry.id;
  if (!is_scene_folder(dir.string())) return;
  int version = 0;
  try {
    version = read_scene_spec((dir / kSpecFile).string()).catalogue_version;
  } catch (const core::InputError&) {
    return;  // damaged: regenerated
  }
  if (version > kCatalogueVersion)
    throw core::InputError(dir.string(), "holds catalogue version " + std::to_string(version) +
                                             ", newer than this build's " +
                                             std::to_string(kCatalogueVersion) +
                                             ": use that build, or another SKYTOPIA_CACHE_DIR");
}

std::string ensure_scene(const CatalogueEntry& entry, const std::string& cache_dir, bool force) {
  const std::filesystem::path dir = std::filesystem::path(cache_dir) / entry.id;
  if (!force && is_cached(entry, cache_dir)) return dir.string();
  refuse_newer_cache(entry, cache_dir);
  save_scene(generate_scene(entry), dir.string());
  return dir.string();
}

std::string scene_dir(const std::string& target) {
  if (std::filesystem::is_directory(target)) return target;
  const CatalogueEntry* e = find_scene(target);
  if (!e) throw core::InputError(target, "not a scene folder or a catalogue scene id");
  // Missing, damaged or of an older catalogue version: generated.
  if (!is_cached(*e, default_cache_dir())) {
    refuse_newer_cache(*e, default_cache_dir());
    std::fprintf(stderr, "generating %s first\n", e->id.c_str());
  }
  return ensure_scene(*e, default_cache_dir());
}

}  // namespace skytopia::scene
