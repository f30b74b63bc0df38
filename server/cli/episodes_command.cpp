#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/nav/difficulty.h"
#include "engine/nav/episode_sampler.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/scene_folder.h"
#include "engine/scene/scene_generator.h"
#include "server/cli/args.h"
#include "server/cli/commands.h"

namespace skytopia::server::cli {

namespace {

namespace fs = std::filesystem;

struct SampleArgs {
  std::string scenes;
  std::string split;
  int count = 100;
  uint64_t seed = 0;
  std::string out;
  std::string difficulty = "hard";
  int max_attempts = nav::SamplerOptions{}.max_attempts_per_episode;
  float min_clearance = nav::SamplerOptions{}.min_clearance;
  float min_geodesic = 0.f, max_geodesic = 0.f;
};

// The scenes to sample: every catalogue scene of --split, or the --scene list.
std::vector<std::string> sample_scenes(const SampleArgs& a) {
  if (a.split.empty() == a.scenes.empty())
    throw core::InputError("--scene", "give either --scene ID[,ID...] or --split train|ood");
  if (a.split.empty()) return split_list(a.scenes);
  if (a.split != "train" && a.split != "ood")
    throw core::InputError("--split", "'" + a.split + "' is not train or ood");
  std::vector<std::string> ids;
  for (const scene::CatalogueEntry& e : scene::catalogue())
    if (scene::split_name(e.split) == a.split) ids.push_back(e.id);
  return ids;
}

void run_sample(const SampleArgs& a) {
  nav::SamplerOptions o;
  o.count = a.count;
  o.seed = a.seed;
  o.min_clearance = a.min_clearance;
  o.min_geodesic = a.min_geodesic;
  o.max_geodesic = a.max_geodesic;
  o.max_attempts_per_episode = a.max_attempts;
  const std::optional<nav::DifficultyLevel> level = nav::parse_difficulty(a.difficulty);
  if (!level)
    throw core::InputError("--difficulty",
                           "'" + a.difficulty + "' is not easy, medium, hard or any");
  o.difficulty = *level;
  const std::vector<std::string> ids = sample_scenes(a);
  if (ids.empty()) throw core::InputError("--scene", "names no scene");
  eval::EpisodeSet all;
  bool catalogue = true;  // only catalogue scenes: the file records the catalogue version
  for (const std::string& id : ids) {
    catalogue = catalogue && scene::find_scene(id) && !fs::is_directory(id);
    const scene::Scene s = scene::load_scene(scene::scene_dir(id), scene::kSpecOnly | scene::kSdf);
    eval::EpisodeSet set = nav::sample_episodes(s, o);
    if (ids.size() > 1)
      std::printf("%-15s %s\n", s.spec.id.c_str(),
                  nav::describe(nav::summarize(set.episodes)).c_str());
    for (eval::Episode& e : set.episodes) all.episodes.push_back(std::move(e));
  }
  if (catalogue) all.catalogue_version = scene::kCatalogueVersion;
  eval::write_episodes(all, a.out);
  std::printf("wrote %zu episodes (difficulty %s) to %s: %s\n", all.episodes.size(),
              nav::difficulty_name(o.difficulty), a.out.c_str(),
              nav::describe(nav::summarize(all.episodes)).c_str());
}

struct InfoArgs {
  std::string file;
  bool json = false;
};

nlohmann::json summary_json(const nav::DifficultySummary& s) {
  return {{"episodes", s.episodes},
          {"measured", s.measured},
          {"mean_geodesic", s.mean_geodesic},
          {"mean_ratio", s.mean_ratio},
          {"line_blocked", s.line_blocked},
          {"mean_angle_over_length", s.mean_angle_over_length},
          {"mean_min_clearance", s.mean_min_clearance},
          {"near_straight", s.near_straight}};
}

// The difficulty of an episode file, per scene and in all.
void run_info(const InfoArgs& a) {
  const eval::EpisodeSet set = eval::read_episodes(a.file);
  std::map<std::string, std::vector<eval::Episode>> by_scene;
  for (const eval::Episode& e : set.episodes) by_scene[e.scene_id].push_back(e);
  const nav::DifficultySummary all = nav::summarize(set.episodes);
  if (a.json) {
    nlohmann::json scenes = nlohmann::json::object();
    for (const auto& [id, episodes] : by_scene) scenes[id] = summary_json(nav::summarize(episodes));
    nlohmann::json out = {{"file", a.file}, {"all", summary_json(all)}, {"scenes", scenes}};
    out["catalogue_version"] =
        set.catalogue_version ? nlohmann::json(*set.catalogue_version) : nlohmann::json(nullptr);
    std::printf("%s\n", out.dump(2).c_str());
    return;
  }
  for (const auto& [id, episodes] : by_scene)
    std::printf("%-15s %4zu episodes: %s\n", id.c_str(), episodes.size(),
                nav::describe(nav::summarize(episodes)).c_str());
  const std::string version =
      set.catalogue_version ? std::to_string(*set.catalogue_version) : std::string("not recorded");
  std::printf("%zu episodes (catalogue version %s): %s\n", all.episodes, version.c_str(),
              nav::describe(all).c_str());
  if (all.measured < all.episodes)
    std::printf("%zu episodes carry no difficulty measures (sampled before they existed)\n",
                all.episodes - all.measured);
}

}  // namespace

void add_episodes_command(CLI::App& app) {
  CLI::App* episodes =
      app.add_subcommand("episodes", "Episode files: sample start-goal pairs, measure them");
  episodes->require_subcommand(1);
  static SampleArgs sa;
  CLI::App* s = episodes->add_subcommand(
      "sample", "Sample mutually reachable start-goal pairs of a scene into a JSON file");
  s->add_option("--scene", sa.scenes, "Catalogue id(s) or scene folder(s), comma-separated");
  s->add_option("--split", sa.split, "Every catalogue scene of this split: train or ood");
  s->add_option("--count", sa.count, "Number of episodes per scene")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  s->add_option("--seed", sa.seed, "Sampler seed")->capture_default_str();
  s->add_option("--out", sa.out, "Episode file to write (JSON)")->required();
  s->add_option("--difficulty", sa.difficulty,
                "easy (straight line free), medium (blocked), hard (blocked and a detour of "
                "ratio >= 1.3 or AOL >= 0.3 rad/m) or any")
      ->capture_default_str();
  s->add_option("--max-attempts", sa.max_attempts,
                "Start-goal pairs tried per episode before giving up")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  s->add_option("--min-clearance", sa.min_clearance, "Clearance at start and goal, metres")
      ->check(CLI::Range(0.1f, 10.f))
      ->capture_default_str();
  s->add_option("--min-geodesic", sa.min_geodesic, "Shortest geodesic, m (0: from scene size)")
      ->check(CLI::Range(0.f, 1000.f));
  s->add_option("--max-geodesic", sa.max_geodesic, "Longest geodesic, m (0: from scene size)")
      ->check(CLI::Range(0.f, 1000.f));
  s->callback([] { run_sample(sa); });

  static InfoArgs ia;
  CLI::App* info = episodes->add_subcommand(
      "info", "Difficulty of an episode file: geodesic, ratio, blocked lines, AOL, clearance");
  info->add_option("file", ia.file, "Episode file (JSON)")->required();
  info->add_flag("--json", ia.json, "Print JSON instead of lines");
  info->callback([] { run_info(ia); });
}

}  // namespace skytopia::server::cli
