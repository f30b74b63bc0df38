#include "server/eval_commands.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"
#include "engine/eval/episode_runner.h"
#include "engine/eval/results_table.h"
#include "engine/nav/episode_sampler.h"
#include "engine/render/renderer.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/scene_folder.h"
#include "policy/config.h"
#include "server/agents.h"
#include "server/benchmarks.h"
#include "server/collect_command.h"
#include "server/dds/messages.h"
#include "server/eval_runs.h"
#include "server/eval_workers.h"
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
    const scene::Scene s = scene::load_scene(scene_dir(id), scene::kSpecOnly | scene::kSdf);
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

struct EvalArgs {
  std::string agent = default_agent();
  std::string checkpoint;
  int rtc = 0;
  std::vector<std::string> episodes;
  std::string benchmark;  ///< "ood" or "val": assets/benchmark/NAME.json, before `episodes`
  std::string modes = "point,image,free";
  std::string seeds = "0,1,2";
  std::string out;
  RunSettings settings;
  int limit = 0;
  std::string shard;    ///< "I/N", or empty for the whole evaluation
  std::string workers;  ///< "dds": hand the runs to `skytopia worker`s; empty: fly them here
  std::string vehicle;  ///< "dds:NAME": fly a sim-node's vehicle; empty: simulate one here
  bool fly_every_seed = false;  ///< fly every seed even when the agent draws nothing from it
  int domain = 0;
  double worker_timeout_s = 5.0;
  double worker_wait_s = 120.0;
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

void write_result(const std::string& out, const eval::EpisodeResult& r, const std::string& json) {
  const std::string path = result_path(out, r);
  fs::create_directories(fs::path(path).parent_path());
  core::write_text_atomic(path, json);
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
  runner_options(a.settings);  // checks --perturb, --limits and --max-steps
  const Shard shard = parse_shard(a.shard);
  if (!a.workers.empty() && a.workers != "dds")
    throw core::InputError("--workers", "'" + a.workers + "' is not dds");
  if (!a.workers.empty()) dds::check_domain(a.domain, "--domain");
  std::string vehicle;
  if (!a.vehicle.empty()) {
    vehicle = dds::parse_vehicle(a.vehicle, "--vehicle");
    if (!a.workers.empty())
      throw core::InputError("--vehicle",
                             "a remote vehicle flies one run at a time: not with --workers");
  }
  const AgentOverrides overrides{.checkpoint = a.checkpoint, .rtc_frozen = a.rtc};
  check_agent(a.agent, overrides);  // before any scene is loaded

  // Episodes, leniently: a malformed episode is reported and skipped.
  int errors = 0;
  std::vector<eval::Episode> episodes;
  std::vector<std::string> files = a.episodes;
  if (!a.benchmark.empty()) files.insert(files.begin(), benchmark_file(a.benchmark));
  for (const std::string& file : files) {
    std::vector<std::string> bad;
    eval::EpisodeSet set = eval::parse_episodes_lenient(core::read_text_file(file), file, &bad);
    check_catalogue_version(set, file);
    for (const std::string& e : bad) std::fprintf(stderr, "skytopia: %s\n", e.c_str()), ++errors;
    for (eval::Episode& e : set.episodes) episodes.push_back(std::move(e));
  }
  if (a.limit > 0 && static_cast<int>(episodes.size()) > a.limit) episodes.resize(a.limit);

  // This shard's runs, in the order of the whole evaluation.
  std::vector<RunSpec> runs;
  size_t r = 0;
  for (const eval::Episode& episode : episodes)
    for (eval::GoalMode mode : modes)
      for (uint64_t seed : seeds)
        if (shard.has(r++)) runs.push_back({episode, a.agent, overrides, mode, seed});

  fs::create_directories(a.out);
  std::vector<eval::EpisodeResult> results;
  Progress bar("eval " + a.agent, runs.size());
  if (a.workers.empty()) {
    RunCache cache(a.settings);
    if (!vehicle.empty()) cache.use_remote_vehicle(vehicle, a.domain);
    const eval::Episode* unloadable = nullptr;  // its scene failed: its other runs are skipped
    // An agent that draws nothing from its seed flies every seed alike when nothing else is
    // seeded (no perturbation, the local vehicle): its first seed is flown, the rest copied.
    const bool may_copy = !a.fly_every_seed && a.settings.perturbation == "none" && vehicle.empty();
    bool seedless = false;                             // known once the first agent is made
    std::map<std::string, eval::EpisodeResult> flown;  // episode and mode → the first seed's run
    size_t copied = 0;
    for (const RunSpec& run : runs) {
      const std::string& id = run.episode.episode_id;
      if (unloadable && unloadable->episode_id == id) {
        bar.step(id);
        continue;
      }
      try {
        cache.load(run.episode.scene_id, id);
      } catch (const core::InputError& e) {
        std::fprintf(stderr, "skytopia: %s\n", e.what());
        ++errors;
        unloadable = &run.episode;
        bar.step(id);
        continue;
      }
      const std::string key = id + "\n" + std::string(eval::goal_mode_name(run.mode));
      if (const auto first = flown.find(key); seedless && first != flown.end()) {
        eval::EpisodeResult result = first->second;
        result.seed = run.seed;
        write_result(a.out, result, eval::format_episode_result(result));
        results.push_back(std::move(result));
        ++copied;
        bar.step(id);
        continue;
      }
      // Outside the run's try: a wrong --agent, --checkpoint or --rtc stops the evaluation.
      const std::unique_ptr<eval::Agent> agent = cache.agent(run);
      seedless = may_copy && !agent->uses_seed();
      try {
        eval::EpisodeResult result = cache.fly(run, *agent);
        write_result(a.out, result, eval::format_episode_result(result));
        if (seedless) flown.emplace(key, result);
        results.push_back(std::move(result));
      } catch (const core::InputError& e) {
        std::fprintf(stderr, "skytopia: %s\n", e.what());
        ++errors;
      }
      bar.step(id);
    }
    if (copied)
      std::fprintf(stderr,
                   "skytopia: %s draws nothing from its seed, so %zu run(s) were copied from the "
                   "same episode's first seed (--fly-every-seed flies them)\n",
                   a.agent.c_str(), copied);
  } else {
    CoordinatorOptions co;
    co.domain = a.domain;
    co.settings = a.settings;
    co.worker_timeout = std::chrono::milliseconds(static_cast<int64_t>(a.worker_timeout_s * 1000));
    co.worker_wait = std::chrono::milliseconds(static_cast<int64_t>(a.worker_wait_s * 1000));
    CoordinatorReport report;
    const std::vector<RunOutcome> outcomes = distribute(
        runs, co, &bar,
        [&](size_t, const RunOutcome& o) {
          if (o.result) write_result(a.out, *o.result, o.json);
        },
        &report);
    for (const RunOutcome& o : outcomes) {
      if (o.result) {
        results.push_back(*o.result);
      } else {
        std::fprintf(stderr, "skytopia: %s (worker %s)\n", o.error.c_str(), o.worker.c_str());
        ++errors;
      }
    }
    std::fprintf(stderr,
                 "skytopia: %zu worker(s) flew the runs; %zu job(s) handed out again, %zu "
                 "duplicate result(s) dropped\n",
                 report.workers, report.reassigned, report.duplicates);
  }
  bar.finish();
  const std::vector<eval::TableRow> rows = eval::aggregate(results);
  const std::string md = eval::format_markdown(rows);
  write_tables(rows, a.out);
  std::printf("%s\n%zu episode runs (%zu episodes x %zu modes x %zu seeds", md.c_str(),
              results.size(), episodes.size(), modes.size(), seeds.size());
  if (shard.count > 1)
    std::printf(", shard %zu/%zu: %zu of them", shard.index, shard.count, runs.size());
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
  std::vector<std::string> texts;           // each result's file, as read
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
      const std::string text = core::read_text_file(f.string());
      eval::EpisodeResult r = eval::parse_episode_result(text, f.string());
      const std::string key = r.agent + "\n" + std::string(eval::goal_mode_name(r.mode)) + "\n" +
                              std::to_string(r.seed) + "\n" + r.episode_id;
      if (!seen.emplace(key, f.string()).second) {
        ++duplicates;
        continue;
      }
      texts.push_back(text);
      results.push_back(std::move(r));
    }
  }
  const std::vector<eval::TableRow> rows = eval::aggregate(results);
  if (!a.out.empty()) {
    // The merged folder is an eval folder like the others: its episodes/ and its tables.
    for (size_t i = 0; i < results.size(); ++i) write_result(a.out, results[i], texts[i]);
    write_tables(rows, a.out);
  }
  std::printf("%s\n%zu episode runs from %zu folder(s)%s%s\n", eval::format_markdown(rows).c_str(),
              results.size(), a.dirs.size(), a.out.empty() ? "" : " -> ", a.out.c_str());
  if (duplicates)
    std::fprintf(stderr,
                 "skytopia: %zu result(s) appeared in more than one folder and counted once\n",
                 duplicates);
}

}  // namespace

void add_eval_commands(CLI::App& app) {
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
  e->add_option("--episodes", ea.episodes, "Episode file(s) (JSON); required without --benchmark")
      ->delimiter(',');
  e->add_option("--benchmark", ea.benchmark,
                "A frozen benchmark of assets/benchmark/: ood (the OOD scenes) or val (train "
                "scenes, for model selection)");
  e->add_option("--modes", ea.modes, "Goal modes: point,image,free")->capture_default_str();
  e->add_option("--seeds", ea.seeds, "Seeds, comma-separated")->capture_default_str();
  e->add_option("--out", ea.out, "Folder for per-episode JSON and the tables; required");
  e->add_option("--renderer", ea.settings.renderer, "auto, cpu or gl")->capture_default_str();
  e->add_option("--threads", ea.settings.threads, "CPU renderer threads (0: all cores)")
      ->check(CLI::Range(0, 256));
  e->add_option("--perturb", ea.settings.perturbation, "none, illumination, noise or blur")
      ->capture_default_str();
  e->add_option("--limits", ea.settings.limits,
                "Command limits: expert (2.5 m/s) or deployment (1 m/s)")
      ->capture_default_str();
  e->add_option("--max-steps", ea.settings.max_steps, "Timeout, control steps")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  e->add_option("--limit", ea.limit, "Run only the first N episodes")
      ->check(CLI::Range(0, 1000000));
  e->add_option("--shard", ea.shard,
                "I/N: fly only the I-th of N deterministic slices of the runs (for a job array); "
                "`eval merge` joins the slices' folders");
  e->add_option("--workers", ea.workers,
                "dds: hand the runs to `skytopia worker` processes on the DDS domain (same "
                "results as flying them here)");
  e->add_option(
      "--vehicle", ea.vehicle,
      "dds:NAME: fly the vehicle of `skytopia sim-node --name NAME` instead of a local one");
  e->add_flag("--fly-every-seed", ea.fly_every_seed,
              "Fly every seed even for an agent that draws nothing from it (expert, BC, ACT, "
              "ViNT, NavMorph, w/ RH), whose later seeds are otherwise copied from the first");
  e->add_option("--domain", ea.domain, "DDS domain of the workers or the vehicle")
      ->check(CLI::Range(0, 230))
      ->capture_default_str();
  e->add_option("--worker-timeout", ea.worker_timeout_s,
                "Seconds of silence after which a worker is lost and its job run elsewhere")
      ->check(CLI::Range(0.5, 3600.0))
      ->capture_default_str();
  e->add_option("--worker-wait", ea.worker_wait_s,
                "Seconds to wait for a first worker before giving up")
      ->check(CLI::Range(1.0, 86400.0))
      ->capture_default_str();
  static MergeArgs ma;
  CLI::App* merge = e->add_subcommand(
      "merge",
      "One Table 1 from several eval --out folders (other agents, or shards of one run); a result "
      "found twice counts once");
  merge->add_option("dirs", ma.dirs, "Eval output folders")
      ->required()
      ->check(CLI::ExistingDirectory);
  merge->add_option("--out", ma.out,
                    "Also write the merged episodes/ and table.md, table.csv and table.json here");
  merge->callback([] { run_merge(ma); });
  e->callback([merge] {
    if (merge->parsed()) return;
    if (ea.episodes.empty() && ea.benchmark.empty()) throw CLI::RequiredError("--episodes");
    if (ea.out.empty()) throw CLI::RequiredError("--out");
    run_eval(ea);
  });

  add_collect_command(app);
}

}  // namespace skytopia::server
