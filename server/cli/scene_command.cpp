#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/error.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/file_io.h"
#include "engine/scene/gaussian_io.h"
#include "engine/scene/mesh_io.h"
#include "engine/scene/procedural/procedural.h"
#include "engine/scene/scene_generator.h"
#include "engine/scene/scene_import.h"
#include "server/cli/commands.h"
#include "server/cli/progress.h"
#include "server/cli/scene_render.h"

namespace skytopia::server::cli {

namespace {

namespace fs = std::filesystem;
using scene::CatalogueEntry;

// Whether a .ply holds a triangle mesh (an element face) rather than Gaussians, from its header.
bool ply_has_faces(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(64 * 1024, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  const size_t end = head.find("end_header");
  return head.substr(0, end).find("element face") != std::string::npos;
}

void print_bounds(const scene::Aabb& b) {
  const Eigen::Vector3f s = b.size();
  std::printf("bounds     [%.2f, %.2f, %.2f] .. [%.2f, %.2f, %.2f] m  (%.1f x %.1f x %.1f m)\n",
              b.min.x(), b.min.y(), b.min.z(), b.max.x(), b.max.y(), b.max.z(), s.x(), s.y(),
              s.z());
}

void print_spec(const scene::SceneSpec& s, const std::string& where) {
  std::printf("scene      %s  (%s, split %s%s)\n", s.id.c_str(), s.family.c_str(), s.split.c_str(),
              s.family == "capture" ? "" : (", seed " + std::to_string(s.seed)).c_str());
  if (!where.empty()) std::printf("folder     %s\n", where.c_str());
  std::printf("gaussians  %zu  (SH degree %d)\n", s.gaussian_count, s.sh_degree);
  if (s.triangle_count)
    std::printf("mesh       %zu triangles\n", s.triangle_count);
  else
    std::printf("mesh       none (collision from the Gaussians' density)\n");
  print_bounds(s.bounds);
  std::printf("flight     z %.2f .. %.2f m\n", s.flight_z_min, s.flight_z_max);
  std::printf("area       %.1f m^2 navigable\n", s.navigable_area_m2);
  std::printf("sdf        %.2f m voxels, from the %s\n", s.sdf_voxel, s.sdf_source.c_str());
}

const CatalogueEntry& entry_or_throw(const std::string& id) {
  const CatalogueEntry* e = scene::find_scene(id);
  if (!e) throw core::InputError(id, "no such scene in the catalogue (see `skytopia scene list`)");
  return *e;
}

// --- list --------------------------------------------------------------------------------------

struct ListOptions {
  bool json = false;
};

void run_list(const ListOptions& o) {
  const auto& entries = scene::catalogue();
  nlohmann::json rows = nlohmann::json::array();
  if (!o.json)
    std::printf("%-15s %-11s %-6s %10s %9s\n", "id", "family", "split", "gaussians", "area_m2");
  double area_sum = 0;
  size_t counts[3] = {0, 0, 0}, ood = 0;
  for (const auto& e : entries) {
    const scene::procedural::ScenePlan plan = scene::procedural::plan_scene(e.family, e.seed);
    area_sum += plan.navigable_area_m2;
    ++counts[static_cast<int>(e.family)];
    ood += e.split == scene::Split::kOod ? 1 : 0;
    if (o.json) {
      rows.push_back({{"id", e.id},
                      {"family", scene::family_name(e.family)},
                      {"split", scene::split_name(e.split)},
                      {"seed", e.seed},
                      {"catalogue_version", scene::kCatalogueVersion},
                      {"gaussians", plan.gaussian_count},
                      {"navigable_area_m2", plan.navigable_area_m2}});
    } else {
      std::printf("%-15s %-11s %-6s %10zu %9.1f\n", e.id.c_str(),
                  std::string(scene::family_name(e.family)).c_str(),
                  std::string(scene::split_name(e.split)).c_str(), plan.gaussian_count,
                  plan.navigable_area_m2);
    }
  }
  if (o.json) {
    std::printf("%s\n", rows.dump(2).c_str());
    return;
  }
  std::printf(
      "%zu scenes: %zu indoor, %zu urban, %zu vegetation; %zu train, %zu ood; mean navigable area "
      "%.0f m^2; catalogue version %d\n",
      entries.size(), counts[0], counts[1], counts[2], entries.size() - ood, ood,
      area_sum / static_cast<double>(entries.size()), scene::kCatalogueVersion);
}

// --- generate ----------------------------------------------------------------------------------

struct GenerateOptions {
  std::string id;
  bool all = false;
  bool force = false;
  std::string out;
};

void run_generate(const GenerateOptions& o) {
  if (o.all == !o.id.empty())
    throw core::InputError("scene generate", "give one scene ID or --all");
  const std::string cache = o.out.empty() ? scene::default_cache_dir() : o.out;
  if (!o.all) {
    const CatalogueEntry& e = entry_or_throw(o.id);
    const std::string dir = scene::ensure_scene(e, cache, o.force);
    print_spec(scene::load_scene(dir, scene::kSpecOnly).spec, dir);
    return;
  }
  const auto& entries = scene::catalogue();
  Progress bar("generating", entries.size());
  for (const auto& e : entries) {
    scene::ensure_scene(e, cache, o.force);
    bar.step(e.id);
  }
  bar.finish();
  std::printf("%zu scenes in %s\n", entries.size(), cache.c_str());
}

// --- info --------------------------------------------------------------------------------------

struct InfoOptions {
  std::string target;
};

void info_file(const std::string& path) {
  const std::string ext = scene::lower_extension(path);
  if (ext == ".obj" || (ext == ".ply" && ply_has_faces(path))) {
    const scene::CollisionMesh m = scene::read_mesh(path);
    std::printf("mesh       %s\n", path.c_str());
    std::printf("triangles  %zu  (%zu vertices)\n", m.triangle_count(), m.vertices.size());
    print_bounds(m.bounds());
    std::printf("area       %.1f m^2 of surface\n", m.area());
    return;
  }
  const scene::GaussianCloud c = scene::read_gaussians(path);
  const scene::Aabb b = c.bounds();
  std::printf("capture    %s\n", path.c_str());
  std::printf("gaussians  %zu  (SH degree %d)\n", c.size(), c.sh_degree);
  print_bounds(b);
  std::printf(
      "area       %.1f m^2 footprint of the bounds (import it to measure the navigable area)\n",
      static_cast<double>(b.size().x() * b.size().y()));
}

void run_info(const InfoOptions& o) {
  if (fs::is_directory(o.target)) {
    print_spec(scene::load_scene(o.target, scene::kSpecOnly).spec, o.target);
    return;
  }
  if (fs::exists(o.target)) {
    info_file(o.target);
    return;
  }
  if (const CatalogueEntry* e = scene::find_scene(o.target)) {
    const std::string dir = (fs::path(scene::default_cache_dir()) / e->id).string();
    if (scene::is_cached(*e, scene::default_cache_dir())) {  // generated, and still current
      print_spec(scene::load_scene(dir, scene::kSpecOnly).spec, dir);
      return;
    }
    const scene::procedural::ScenePlan p = scene::procedural::plan_scene(e->family, e->seed);
    std::printf(
        "scene      %s  (%s, split %s, seed %llu)  not generated yet: skytopia scene generate %s\n",
        e->id.c_str(), std::string(scene::family_name(e->family)).c_str(),
        std::string(scene::split_name(e->split)).c_str(), static_cast<unsigned long long>(e->seed),
        e->id.c_str());
    std::printf("gaussians  %zu  (SH degree 0)\n", p.gaussian_count);
    std::printf("mesh       %zu triangles\n", p.mesh.triangle_count());
    print_bounds(p.bounds);
    std::printf("flight     z %.2f .. %.2f m\n", p.flight_z_min, p.flight_z_max);
    std::printf("area       %.1f m^2 navigable\n", p.navigable_area_m2);
    return;
  }
  throw core::InputError(o.target, "not a file, a scene folder or a catalogue scene id");
}

// --- import ------------------------------------------------------------------------------------

struct ImportArgs {
  std::string file;
  std::string out;
  std::string scale = "auto";
  scene::ImportOptions options;
};

void run_import(const ImportArgs& a) {
  const std::string ext = scene::lower_extension(a.file);
  if (ext != ".ply" && ext != ".splat")
    throw core::InputError(a.file, "unknown extension '" + ext + "' (expected .ply or .splat)");
  scene::ImportOptions options = a.options;
  if (a.scale != "auto") {
    char* end = nullptr;
    const float v = std::strtof(a.scale.c_str(), &end);
    if (a.scale.empty() || *end != '\0' || !(v > 0.f) || !std::isfinite(v))
      throw core::InputError("--scale " + a.scale, "expected a positive number or auto");
    options.scale = v;
  }
  if (options.id.empty()) options.id = fs::path(a.out).filename().string();
  const scene::Scene s = scene::import_capture(a.file, options);
  scene::save_scene(s, a.out);
  if (a.scale == "auto" && s.spec.transform.scale != 1.f)
    std::printf("note       capture scaled by %.4g to about %.0f m across (set it with --scale)\n",
                s.spec.transform.scale, static_cast<double>(scene::kAutoScaleTarget));
  print_spec(s.spec, a.out);
}

}  // namespace

void add_scene_command(CLI::App& app) {
  CLI::App* scene = app.add_subcommand("scene", "List, generate, import and inspect scenes");
  scene->require_subcommand(1);

  static ListOptions list;
  CLI::App* l = scene->add_subcommand(
      "list", "Print the 94-scene catalogue: id, family, split, Gaussians, area");
  l->add_flag("--json", list.json, "Print JSON instead of a table");
  l->callback([] { run_list(list); });

  static GenerateOptions gen;
  CLI::App* g = scene->add_subcommand("generate", "Generate catalogue scenes into the cache");
  g->add_option("id", gen.id, "Catalogue scene id, e.g. urban-07");
  g->add_flag("--all", gen.all, "Generate every catalogue scene");
  g->add_flag("--force", gen.force, "Regenerate even when the cache holds the scene");
  g->add_option("--out", gen.out,
                "Cache folder (default $SKYTOPIA_CACHE_DIR or ~/.cache/skytopia/scenes)");
  g->callback([] { run_generate(gen); });

  static InfoOptions info;
  CLI::App* i =
      scene->add_subcommand("info", "Print counts, SH degree, bounds and area of a scene or file");
  i->add_option("target", info.target, "Catalogue id, scene folder, or .ply/.splat/.obj file")
      ->required();
  i->callback([] { run_info(info); });

  static ImportArgs imp;
  CLI::App* m =
      scene->add_subcommand("import", "Turn a 3DGS capture (.ply or .splat) into a scene folder");
  m->add_option("file", imp.file, "INRIA .ply or antimatter15 .splat file")->required();
  m->add_option("--mesh", imp.options.mesh_path,
                "Collision mesh (.obj or .ply) in the capture's frame");
  m->add_option("--up", imp.options.up, "Capture axis that points up: x, y, z with optional sign")
      ->capture_default_str();
  m->add_option("--scale", imp.scale,
                "Capture units to metres, or auto: 1 unless the capture spans an implausible size, "
                "then whatever makes it 30 m across")
      ->capture_default_str();
  m->add_option("--id", imp.options.id, "Scene id (default: the output folder's name)");
  m->add_option("--out", imp.out, "Scene folder to write")->required();
  m->callback([] { run_import(imp); });

  add_render_commands(*scene);
}

}  // namespace skytopia::server::cli
