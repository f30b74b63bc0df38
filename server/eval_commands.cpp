#include "server/eval_commands.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"
#include "engine/eval/episode_runner.h"
#include "engine/eval/results_table.h"
#include "engine/nav/episode_sampler.h"
#include "engine/render/renderer.h"
#include "engine/scene/scene_folder.h"
#include "policy/config.h"
#include "server/agents.h"
#include "server/collect_command.h"
#include "server/progress.h"
#include "server/scene_args.h"

namespace skytopia::server {

namespace {

namespace fs = std::filesystem;

// Writes Table 1 in Markdown, CSV and JSON into `out`.
void write_tables(const std::vector<eval::TableRow>& rows, const std::string& out) {
  fs::create_directories(out);
  core::write_text_atomic((fs::path(out) / "table.md").string(), eval::format_markdown(rows));
  core::write_text_atomic((fs::path(out) / "table.csv").string(), eval::format_csv(rows));
  core::write_text_atomic((fs::path(out) / "table.json").string(), eval::format_table_json(rows));
}

struct SampleArgs {
  std::string scene;
  int count = 100;
  uint64_t seed = 0;
  std::string out;
  float min_clearance = nav::SamplerOptions{}.min_clearance;
  float min_geodesic = 0.f, max_geodesic = 0.f;
};

void run_sample(const SampleArgs& a) {
  const scene::Scene s = scene::load_scene(scene_dir(a.scene), scene::kSpecOnly | scene::kSdf);
  nav::SamplerOptions o;
  o.count = a.count;
  o.seed = a.seed;
  o.min_clearance = a.min_clearance;
  o.min_geodesic = a.min_geodesic;
  o.max_geodesic = a.max_geodesic;
  const eval::EpisodeSet set = nav::sample_episodes(s, o);
  eval::write_episodes(set, a.out);
  double geodesic = 0.0;
  int straight = 0;
  for (const eval::Episode& e : set.episodes) {
    geodesic += e.geodesic_distance;
    straight += e.geodesic_distance < o.min_ratio * e.euclidean_distance ? 1 : 0;
  }
  std::printf("wrote %zu episodes of %s to %s (mean geodesic %.1f m, %d near-straight)\n",
              set.episodes.size(), s.spec.id.c_str(), a.out.c_str(),
              geodesic / static_cast<double>(set.episodes.size()), straight);
}

struct EvalArgs {
  std::string agent = default_agent();
  std::string checkpoint;
  int rtc = 0;
  std::vector<std::string> episodes;
  std::string modes = "point,image,free";
  std::string seeds = "0,1,2";
  std::string out;
  std::string renderer = "auto";
  int threads = 0;
  std::string perturbation = "none";
  std::string limits = "expert";
  int max_steps = eval::kMaxSteps;
  int limit = 0;
  std::string shard;  ///< "I/N", or empty for the whole evaluation
};

// Which runs of an evaluation this process flies: run r (episodes × modes × seeds, in that
// order) belongs to shard r mod N, so the N shards split it deterministically and evenly.
struct Shard {
  size_t index = 0, count = 1;
  bool has(size_t run) const { return run % count == index; }
};

Shard parse_shard(const std::string& text) {
  if (text.empty()) return {};
  size_t i = 0, n = 0;
  char slash = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%zu%c%zu%c", &i, &slash, &n, &extra) != 3 || slash != '/' ||
      n < 1 || n > 100000 || i >= n)
    throw core::InputError("--shard", "'" + text + "' is not I/N with 0 <= I < N <= 100000");
  return {i, n};
}

// A scene loaded once for every episode that uses it, with the renderer holding its cloud.
struct LoadedScene {
  scene::Scene scene;
  bool cloud_set = false;
};

std::string file_name(const std::string& episode_id) {
  std::string s = episode_id;
  for (char& c : s)
    if (c == '/' || c == '\\' || c == ' ') c = '_';
  return s + ".json";
}

void run_eval(const EvalArgs& a) {
  std::vector<eval::GoalMode> modes;
  for (const std::string& m : split_list(a.modes)) {
    const auto mode = eval::parse_goal_mode(m);
    if (!mode) throw core::InputError("--modes", "'" + m + "' is not point, image or free");
    modes.push_back(*mode);
  }
  if (modes.empty()) throw core::InputError("--modes", "give at least one mode");
  std::vector<uint64_t> seeds;
  for (float s : parse_numbers(a.seeds, "--seeds")) {
    if (s < 0 || s != std::floor(s)) throw core::InputError("--seeds", "seeds are integers >= 0");
    seeds.push_back(static_cast<uint64_t>(s));
  }
  const auto perturbation = eval::parse_perturbation(a.perturbation);
  if (!perturbation)
    throw core::InputError("--perturb",
                           "'" + a.perturbation + "' is not none, illumination, noise or blur");
  eval::RunnerOptions options;
  options.max_steps = a.max_steps;
  options.perturbation = *perturbation;
  if (a.limits == "deployment")
    options.limits = physics::CommandLimits::deployment();
  else if (a.limits != "expert")
    throw core::InputError("--limits", "'" + a.limits + "' is not expert or deployment");
  const Shard shard = parse_shard(a.shard);
  const AgentOverrides overrides{.checkpoint = a.checkpoint, .rtc_frozen = a.rtc};
  check_agent(a.agent, overrides);  // before any scene is loaded

  // Episodes, leniently: a malformed episode is reported and skipped.
  int errors = 0;
  std::vector<eval::Episode> episodes;
  for (const std::string& file : a.episodes) {
    std::vector<std::string> bad;
    eval::EpisodeSet set = eval::parse_episodes_lenient(core::read_text_file(file), file, &bad);
    for (const std::string& e : bad) std::fprintf(stderr, "skytopia: %s\n", e.c_str()), ++errors;
    for (eval::Episode& e : set.episodes) episodes.push_back(std::move(e));
  }
  if (a.limit > 0 && static_cast<int>(episodes.size()) > a.limit) episodes.resize(a.limit);

  fs::create_directories(a.out);
  std::unique_ptr<render::Renderer> renderer;
  std::map<std::string, std::unique_ptr<LoadedScene>> scenes;
  std::vector<eval::EpisodeResult> results;
  const size_t per_episode = modes.size() * seeds.size();
  size_t mine = 0;
  for (size_t r = 0; r < episodes.size() * per_episode; ++r) mine += shard.has(r);
  Progress bar("eval " + a.agent, mine);
  size_t run = 0;  // the index of the episode's first run
  for (const eval::Episode& episode : episodes) {
    const size_t first = run;
    run += per_episode;
    size_t here = 0;
    for (size_t r = first; r < run; ++r) here += shard.has(r);
    if (here == 0) continue;  // another shard's episode: load nothing for it
    LoadedScene* loaded = nullptr;
    try {
      auto& slot = scenes[episode.scene_id];
      if (!slot) {
        auto l = std::make_unique<LoadedScene>();
        l->scene = scene::load_scene(scene_dir(episode.scene_id));
        slot = std::move(l);
      }
      loaded = slot.get();
    } catch (const core::InputError& e) {
      std::fprintf(stderr, "skytopia: episode %s: unknown or unreadable scene: %s\n",
                   episode.episode_id.c_str(), e.what());
      ++errors;
      scenes.erase(episode.scene_id);
      for (size_t k = 0; k < here; ++k) bar.step(episode.episode_id);
      continue;
    }
    std::unique_ptr<eval::Agent> agent = make_agent(a.agent, loaded->scene, overrides);
    if (agent->uses_images()) {
      if (!renderer) renderer = render::make_renderer(render::parse_backend(a.renderer), a.threads);
      if (!loaded->cloud_set) {
        for (auto& [id, other] : scenes) other->cloud_set = false;
        renderer->set_cloud(loaded->scene.gaussians, loaded->scene.spec.transform);
        loaded->cloud_set = true;
      }
    }
    eval::EpisodeRunner runner(loaded->scene, renderer.get(), options);
    size_t r = first;
    for (eval::GoalMode mode : modes)
      for (uint64_t seed : seeds) {
        if (!shard.has(r++)) continue;
        try {
          eval::EpisodeResult r = runner.run(episode, *agent, mode, seed);
          const fs::path dir = fs::path(a.out) / "episodes" / agent->name() /
                               std::string(eval::goal_mode_name(mode)) /
                               ("seed" + std::to_string(seed));
          fs::create_directories(dir);
          core::write_text_atomic((dir / file_name(episode.episode_id)).string(),
                                  eval::format_episode_result(r));
          results.push_back(std::move(r));
        } catch (const core::InputError& e) {
          std::fprintf(stderr, "skytopia: %s\n", e.what());
          ++errors;
        }
        bar.step(episode.episode_id);
      }
  }
  bar.finish();
  const std::vector<eval::TableRow> rows = eval::aggregate(results);
  const std::string md = eval::format_markdown(rows);
  write_tables(rows, a.out);
  std::printf("%s\n%zu episode runs (%zu episodes x %zu modes x %zu seeds", md.c_str(),
              results.size(), episodes.size(), modes.size(), seeds.size());
  if (shard.count > 1) std::printf(", shard %zu/%zu: %zu of them", shard.index, shard.count, mine);
  std::printf(") -> %s\n", a.out.c_str());
  if (errors)
    throw core::InputError(a.episodes.empty() ? "--episodes" : a.episodes.front(),
                           std::to_string(errors) + " episode(s) could not be run (see above)");
}

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out;
};

// One Table 1 from the per-episode results of several eval folders: other agents' runs, or the
// shards of one run. A result found twice (the same agent, mode, seed and episode) counts once.
void run_merge(const MergeArgs& a) {
  std::vector<eval::EpisodeResult> results;
  std::map<std::string, std::string> seen;  // key → the file it was read from
  size_t duplicates = 0;
  for (const std::string& dir : a.dirs) {
    const fs::path root = fs::path(dir) / "episodes";
    if (!fs::is_directory(root))
      throw core::InputError(dir, "has no episodes/ folder: not the --out of `skytopia eval`");
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(root))
      if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw core::InputError(dir, "holds no episode results");
    for (const fs::path& f : files) {
      eval::EpisodeResult r =
          eval::parse_episode_result(core::read_text_file(f.string()), f.string());
      const std::string key = r.agent + "\n" + std::string(eval::goal_mode_name(r.mode)) + "\n" +
                              std::to_string(r.seed) + "\n" + r.episode_id;
      if (!seen.emplace(key, f.string()).second) {
        ++duplicates;
        continue;
      }
      results.push_back(std::move(r));
    }
  }
  const std::vector<eval::TableRow> rows = eval::aggregate(results);
  if (!a.out.empty()) write_tables(rows, a.out);
  std::printf("%s\n%zu episode runs from %zu folder(s)%s%s\n", eval::format_markdown(rows).c_str(),
              results.size(), a.dirs.size(), a.out.empty() ? "" : " -> ", a.out.c_str());
  if (duplicates)
    std::fprintf(stderr,
                 "skytopia: %zu result(s) appeared in more than one folder and counted once\n",
                 duplicates);
}

}  // namespace

void add_eval_commands(CLI::App& app) {
  CLI::App* episodes = app.add_subcommand("episodes", "Episode files: sample start-goal pairs");
  episodes->require_subcommand(1);
  static SampleArgs sa;
  CLI::App* s = episodes->add_subcommand(
      "sample", "Sample mutually reachable start-goal pairs of a scene into a JSON file");
  s->add_option("--scene", sa.scene, "Catalogue id or scene folder")->required();
  s->add_option("--count", sa.count, "Number of episodes")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  s->add_option("--seed", sa.seed, "Sampler seed")->capture_default_str();
  s->add_option("--out", sa.out, "Episode file to write (JSON)")->required();
  s->add_option("--min-clearance", sa.min_clearance, "Clearance at start and goal, metres")
      ->check(CLI::Range(0.1f, 10.f))
      ->capture_default_str();
  s->add_option("--min-geodesic", sa.min_geodesic, "Shortest geodesic, m (0: from scene size)")
      ->check(CLI::Range(0.f, 1000.f));
  s->add_option("--max-geodesic", sa.max_geodesic, "Longest geodesic, m (0: from scene size)")
      ->check(CLI::Range(0.f, 1000.f));
  s->callback([] { run_sample(sa); });

  static EvalArgs ea;
  CLI::App* e = app.add_subcommand(
      "eval", "Fly an agent through episode files with the paper's protocol; print Table 1");
  std::string names;
  for (const std::string& n : agent_names()) names += (names.empty() ? "" : ", ") + n;
  e->add_option("--agent", ea.agent, "Agent name (" + names + ")")->capture_default_str();
  std::string methods;
  for (const char* m : policy::kMethods) methods += (methods.empty() ? "" : ", ") + std::string(m);
  e->add_option("--checkpoint", ea.checkpoint,
                "Fly these policy weights (a run's deployed.pt or checkpoint.pt); --agent names "
                "their method (" +
                    methods + ")");
  e->add_option("--rtc", ea.rtc,
                "Real-time chunking: commands the Skytopia policy holds back (0-3)")
      ->check(CLI::Range(0, 3))
      ->capture_default_str();
  // Required unless the merge verb runs instead (checked in the callback).
  e->add_option("--episodes", ea.episodes, "Episode file(s) (JSON); required")->delimiter(',');
  e->add_option("--modes", ea.modes, "Goal modes: point,image,free")->capture_default_str();
  e->add_option("--seeds", ea.seeds, "Seeds, comma-separated")->capture_default_str();
  e->add_option("--out", ea.out, "Folder for per-episode JSON and the tables; required");
  e->add_option("--renderer", ea.renderer, "auto, cpu or gl")->capture_default_str();
  e->add_option("--threads", ea.threads, "CPU renderer threads (0: all cores)")
      ->check(CLI::Range(0, 256));
  e->add_option("--perturb", ea.perturbation, "none, illumination, noise or blur")
      ->capture_default_str();
  e->add_option("--limits", ea.limits, "Command limits: expert (2.5 m/s) or deployment (1 m/s)")
      ->capture_default_str();
  e->add_option("--max-steps", ea.max_steps, "Timeout, control steps")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  e->add_option("--limit", ea.limit, "Run only the first N episodes")
      ->check(CLI::Range(0, 1000000));
  e->add_option("--shard", ea.shard,
                "I/N: fly only the I-th of N deterministic slices of the runs (for a job array); "
                "`eval merge` joins the slices' folders");
  static MergeArgs ma;
  CLI::App* merge = e->add_subcommand(
      "merge",
      "One Table 1 from several eval --out folders (other agents, or shards of one run); a result "
      "found twice counts once");
  merge->add_option("dirs", ma.dirs, "Eval output folders")
      ->required()
      ->check(CLI::ExistingDirectory);
  merge->add_option("--out", ma.out, "Also write table.md, table.csv and table.json here");
  merge->callback([] { run_merge(ma); });
  e->callback([merge] {
    if (merge->parsed()) return;
    if (ea.episodes.empty()) throw CLI::RequiredError("--episodes");
    if (ea.out.empty()) throw CLI::RequiredError("--out");
    run_eval(ea);
  });

  add_collect_command(app);
}

}  // namespace skytopia::server
