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
#include "engine/eval/evaluation.h"
#include "engine/eval/results_table.h"
#include "engine/nav/episode_sampler.h"
#include "engine/render/image_io.h"
#include "engine/render/renderer.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/scene_folder.h"
#include "policy/config.h"
#include "server/agents/agents.h"
#include "server/agents/eval_runs.h"
#include "server/agents/eval_workers.h"
#include "server/cli/args.h"
#include "server/cli/benchmarks.h"
#include "server/cli/commands.h"
#include "server/cli/progress.h"
#include "server/dds/messages.h"

namespace skytopia::server::cli {

namespace {

namespace fs = std::filesystem;

// Writes Table 1 in Markdown, CSV and JSON into `out`.
void write_tables(const std::vector<eval::TableRow>& rows, const std::string& out) {
  fs::create_directories(out);
  core::write_text_atomic((fs::path(out) / "table.md").string(), eval::format_markdown(rows));
  core::write_text_atomic((fs::path(out) / "table.csv").string(), eval::format_csv(rows));
  core::write_text_atomic((fs::path(out) / "table.json").string(), eval::format_table_json(rows));
}

struct EvalArgs {
  std::string agent = agents::default_agent();
  std::string checkpoint;
  int rtc = 0;
  std::vector<std::string> episodes;
  std::string benchmark;  ///< "ood" or "val": assets/benchmark/NAME.json, before `episodes`
  std::string modes = "point,image,free";
  std::string seeds = "0,1,2";
  std::string out;
  agents::RunSettings settings;
  int limit = 0;
  std::string shard;    ///< "I/N", or empty for the whole evaluation
  std::string workers;  ///< "dds": hand the runs to `skytopia worker`s; empty: fly them here
  std::string vehicle;  ///< "dds:NAME": fly a sim-node's vehicle; empty: simulate one here
  bool fly_every_seed = false;  ///< fly every seed even when the agent draws nothing from it
  bool pictures = false;        ///< write Agent::picture() beside each episode's JSON
  int domain = 0;
  double worker_timeout_s = 5.0;
  double worker_wait_s = 120.0;
};

void write_result(const std::string& out, const eval::EpisodeResult& r, const std::string& json) {
  const std::string path = agents::result_path(out, r);
  fs::create_directories(fs::path(path).parent_path());
  core::write_text_atomic(path, json);
}

// The agent's picture of its flight, as PNG beside the episode's JSON; nothing for agents without.
void write_picture(const std::string& out, const eval::EpisodeResult& r, const eval::Agent& agent) {
  const std::optional<render::Frame> picture = agent.picture();
  if (!picture) return;
  fs::path path = agents::result_path(out, r);
  render::write_png(*picture, path.replace_extension(".png").string());
}

std::vector<uint64_t> parse_seeds(const std::string& text) {
  std::vector<uint64_t> seeds;
  for (float s : parse_numbers(text, "--seeds")) {
    if (s < 0 || s != std::floor(s)) throw core::InputError("--seeds", "seeds are integers >= 0");
    seeds.push_back(static_cast<uint64_t>(s));
  }
  return seeds;
}

// The flags that must be right before any scene is loaded. Returns the remote vehicle's name
// (empty: one is simulated here).
std::string check_flags(const EvalArgs& a, const agents::AgentOverrides& overrides) {
  agents::runner_options(a.settings);  // checks --perturb, --limits and --max-steps
  if (!a.workers.empty() && a.workers != "dds")
    throw core::InputError("--workers", "'" + a.workers + "' is not dds");
  if (!a.workers.empty()) dds::check_domain(a.domain, "--domain");
  if (!a.workers.empty() && a.pictures)
    throw core::InputError("--pictures", "the workers keep their agents: not with --workers");
  std::string vehicle;
  if (!a.vehicle.empty()) {
    vehicle = dds::parse_vehicle(a.vehicle, "--vehicle");
    if (!a.workers.empty())
      throw core::InputError("--vehicle",
                             "a remote vehicle flies one run at a time: not with --workers");
  }
  agents::check_agent(a.agent, overrides);
  return vehicle;
}

// The episodes of --benchmark and --episodes, leniently: a malformed episode is reported, counted
// in `errors` and skipped.
std::vector<eval::Episode> read_episodes(const EvalArgs& a, int* errors) {
  std::vector<eval::Episode> episodes;
  std::vector<std::string> files = a.episodes;
  if (!a.benchmark.empty()) files.insert(files.begin(), benchmark_file(a.benchmark));
  for (const std::string& file : files) {
    std::vector<std::string> bad;
    eval::EpisodeSet set = eval::parse_episodes_lenient(core::read_text_file(file), file, &bad);
    check_catalogue_version(set, file);
    for (const std::string& e : bad) std::fprintf(stderr, "skytopia: %s\n", e.c_str()), ++*errors;
    for (eval::Episode& e : set.episodes) episodes.push_back(std::move(e));
  }
  if (a.limit > 0 && static_cast<int>(episodes.size()) > a.limit) episodes.resize(a.limit);
  return episodes;
}

struct Flown {
  std::vector<eval::EpisodeResult> results;
  int errors = 0;
};

// Flies the runs here, one after another. A run whose scene cannot be loaded is reported and
// skipped with the episode's other runs; an agent that draws nothing from its seed flies only its
// first seed of each episode and mode when eval::may_copy_seeds allows, and the rest are copied.
void fly_here(const EvalArgs& a, const std::vector<agents::RunSpec>& runs,
              const std::string& vehicle, Progress& bar, Flown* out) {
  agents::RunCache cache(a.settings);
  if (!vehicle.empty()) cache.use_remote_vehicle(vehicle, a.domain);
  const eval::Episode* unloadable = nullptr;
  bool seedless = false;                             // known once the first agent is made
  std::map<std::string, eval::EpisodeResult> flown;  // episode and mode → the first seed's run
  size_t copied = 0;
  for (const agents::RunSpec& run : runs) {
    const std::string& id = run.episode.episode_id;
    if (unloadable && unloadable->episode_id == id) {
      bar.step(id);
      continue;
    }
    try {
      cache.load(run.episode);
    } catch (const core::InputError& e) {
      std::fprintf(stderr, "skytopia: %s\n", e.what());
      ++out->errors;
      unloadable = &run.episode;
      bar.step(id);
      continue;
    }
    const std::string key = id + "\n" + std::string(eval::goal_mode_name(run.mode));
    if (const auto first = flown.find(key); seedless && first != flown.end()) {
      eval::EpisodeResult result = first->second;
      result.seed = run.seed;
      write_result(a.out, result, eval::format_episode_result(result));
      out->results.push_back(std::move(result));
      ++copied;
      bar.step(id);
      continue;
    }
    // Outside the run's try: a wrong --agent, --checkpoint or --rtc stops the evaluation.
    const std::unique_ptr<eval::Agent> agent = cache.agent(run);
    seedless = eval::may_copy_seeds(agent->uses_seed(), a.settings.perturbation != "none",
                                    !vehicle.empty(), a.fly_every_seed);
    try {
      eval::EpisodeResult result = cache.fly(run, *agent);
      write_result(a.out, result, eval::format_episode_result(result));
      if (a.pictures) write_picture(a.out, result, *agent);
      if (seedless) flown.emplace(key, result);
      out->results.push_back(std::move(result));
    } catch (const core::InputError& e) {
      std::fprintf(stderr, "skytopia: %s\n", e.what());
      ++out->errors;
    }
    bar.step(id);
  }
  if (copied)
    std::fprintf(stderr,
                 "skytopia: %s draws nothing from its seed, so %zu run(s) were copied from the "
                 "same episode's first seed (--fly-every-seed flies them)\n",
                 a.agent.c_str(), copied);
}

// Hands the runs to the `skytopia worker`s of --domain.
void fly_on_workers(const EvalArgs& a, const std::vector<agents::RunSpec>& runs, Progress& bar,
                    Flown* out) {
  agents::CoordinatorOptions co;
  co.domain = a.domain;
  co.settings = a.settings;
  co.worker_timeout = std::chrono::milliseconds(static_cast<int64_t>(a.worker_timeout_s * 1000));
  co.worker_wait = std::chrono::milliseconds(static_cast<int64_t>(a.worker_wait_s * 1000));
  agents::CoordinatorReport report;
  const std::vector<agents::RunOutcome> outcomes = agents::distribute(
      runs, co,
      [&](size_t run, const agents::RunOutcome& o) {
        if (o.result) write_result(a.out, *o.result, o.json);
        bar.step(runs[run].episode.episode_id);
      },
      &report);
  for (const agents::RunOutcome& o : outcomes) {
    if (o.result) {
      out->results.push_back(*o.result);
    } else {
      std::fprintf(stderr, "skytopia: %s (worker %s)\n", o.error.c_str(), o.worker.c_str());
      ++out->errors;
    }
  }
  std::fprintf(stderr,
               "skytopia: %zu worker(s) flew the runs; %zu job(s) handed out again, %zu "
               "duplicate result(s) dropped\n",
               report.workers, report.reassigned, report.duplicates);
}

void run_eval(const EvalArgs& a) {
  const std::vector<eval::GoalMode> modes = parse_modes(a.modes, "--modes");
  const std::vector<uint64_t> seeds = parse_seeds(a.seeds);
  const eval::Shard shard = eval::parse_shard(a.shard, "--shard");
  const agents::AgentOverrides overrides{.checkpoint = a.checkpoint, .rtc_frozen = a.rtc};
  const std::string vehicle = check_flags(a, overrides);
  Flown flown;
  const std::vector<eval::Episode> episodes = read_episodes(a, &flown.errors);
  std::vector<agents::RunSpec> runs;
  for (const eval::PlannedRun& r : eval::plan_runs(episodes.size(), modes, seeds, shard))
    runs.push_back({episodes[r.episode], a.agent, overrides, r.mode, r.seed});

  fs::create_directories(a.out);
  Progress bar("eval " + a.agent, runs.size());
  if (a.workers.empty())
    fly_here(a, runs, vehicle, bar, &flown);
  else
    fly_on_workers(a, runs, bar, &flown);
  bar.finish();
  const std::vector<eval::TableRow> rows = eval::aggregate(flown.results);
  write_tables(rows, a.out);
  std::printf("%s\n%zu episode runs (%zu episodes x %zu modes x %zu seeds",
              eval::format_markdown(rows).c_str(), flown.results.size(), episodes.size(),
              modes.size(), seeds.size());
  if (shard.count > 1)
    std::printf(", shard %zu/%zu: %zu of them", shard.index, shard.count, runs.size());
  std::printf(") -> %s\n", a.out.c_str());
  if (flown.errors)
    throw core::InputError(
        a.episodes.empty() ? "--episodes" : a.episodes.front(),
        std::to_string(flown.errors) + " episode(s) could not be run (see above)");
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

void add_eval_command(CLI::App& app) {
  static EvalArgs ea;
  CLI::App* e = app.add_subcommand(
      "eval", "Fly an agent through episode files with the paper's protocol; print Table 1");
  std::string names;
  for (const std::string& n : agents::names()) names += (names.empty() ? "" : ", ") + n;
  e->add_option("--agent", ea.agent, "Agent name (" + names + ")")->capture_default_str();
  std::string methods;
  for (const char* m : policy::kMethods) methods += (methods.empty() ? "" : ", ") + std::string(m);
  e->add_option("--checkpoint", ea.checkpoint,
                "Fly these policy weights (a run's deployed.pt or checkpoint.pt); --agent names "
                "their method (" +
                    methods +
                    "); reactive-mono and map-mono take a depth net from train-depth, and "
                    "skytopia-map the Skytopia policy it flies as its pilot");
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
  e->add_flag("--pictures", ea.pictures,
              "Write a PNG beside each episode's JSON of what the agent built in flight: the map, "
              "track and plan of map-depth and map-mono");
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
}

}  // namespace skytopia::server::cli
