#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/core/rng.h"
#include "engine/eval/demonstrations.h"
#include "engine/eval/recorder.h"
#include "engine/nav/episode_sampler.h"
#include "engine/nav/expert_agent.h"
#include "engine/nav/scene_cache.h"
#include "engine/render/renderer.h"
#include "engine/scene/catalogue.h"
#include "server/agents/agents.h"
#include "server/cli/args.h"
#include "server/cli/commands.h"
#include "server/cli/progress.h"

namespace skytopia::server::cli {

namespace {

struct CollectArgs {
  std::string split = "train";
  int per_scene = 10;
  std::string out;
  std::string scenes;
  uint64_t seed = 0;
  std::string renderer = "auto";
  int threads = 0;
  int image_size = 64;
  std::string difficulty = "any";
  float dart = 0.3f;
  std::vector<float> hold_s = {1.f, 2.f};
  int round = 0;
  std::string dagger;
  std::string learner = "skytopia";
  float beta = 0.5f;
  std::string modes = "point,image,free";
  int shard_flights = 32;
  int max_steps = eval::kMaxSteps;
};

std::vector<const scene::CatalogueEntry*> chosen_scenes(const CollectArgs& a) {
  if (a.split != "train")
    throw core::InputError("--split", "'" + a.split +
                                          "': demonstrations come from train scenes only; OOD "
                                          "scenes are held out for evaluation");
  std::vector<const scene::CatalogueEntry*> out;
  if (a.scenes.empty()) {
    for (const scene::CatalogueEntry& e : scene::catalogue())
      if (e.split == scene::Split::kTrain) out.push_back(&e);
    return out;
  }
  for (const std::string& id : split_list(a.scenes)) {
    const scene::CatalogueEntry* e = scene::find_scene(id);
    if (!e) throw core::InputError("--scenes", "'" + id + "' is not a catalogue scene");
    if (e->split != scene::Split::kTrain)
      throw core::InputError("--scenes", "'" + id + "' is an OOD scene, held out from training");
    out.push_back(e);
  }
  return out;
}

void check_args(const CollectArgs& a) {
  if (a.hold_s.size() != 2 || !(a.hold_s[0] >= 0.f) || !(a.hold_s[1] >= a.hold_s[0]))
    throw core::InputError("--hold", "must be MIN,MAX seconds with 0 <= MIN <= MAX");
  if (!nav::parse_difficulty(a.difficulty))
    throw core::InputError("--difficulty",
                           "'" + a.difficulty + "' is not easy, medium, hard or any");
  if (a.dagger.empty() != (a.round == 0))
    throw core::InputError(a.dagger.empty() ? "--round" : "--dagger",
                           "a DAgger round (--round 1 or more) flies a --dagger checkpoint, and "
                           "round 0 (the expert's) flies none");
  if (!a.dagger.empty())
    agents::check_agent(a.learner, {.checkpoint = a.dagger}, "--learner", "--dagger");
  parse_modes(a.modes, "--modes");
}

// Everything collection needs of one scene.
struct SceneWork {
  const scene::CatalogueEntry* entry;
  std::shared_ptr<nav::CachedScene> scene;
  eval::EpisodeSet episodes;
};

// The scene's episodes: the same for every run with the same seed and round, whatever the count
// already done, since the sampler is sequential.
eval::EpisodeSet scene_episodes(const SceneWork& w, const CollectArgs& a) {
  nav::SamplerOptions o;
  o.count = a.per_scene;
  o.seed = core::Rng(a.seed).fork(w.entry->seed).next();
  if (a.round > 0) o.seed = core::Rng(o.seed).fork(static_cast<uint64_t>(a.round)).next();
  o.difficulty = *nav::parse_difficulty(a.difficulty);
  return nav::sample_episodes(w.scene->scene, w.scene->grid(), o);
}

// The recording settings of flight `index`, drawn from its own stream.
eval::RecordOptions flight_options(const CollectArgs& a, const SceneWork& w, int index,
                                   const std::vector<eval::GoalMode>& modes) {
  core::Rng rng(core::Rng(a.seed ^ 0xC011EC7ULL)
                    .fork(w.entry->seed)
                    .fork(static_cast<uint64_t>(a.round) * 100003 + static_cast<uint64_t>(index))
                    .next());
  eval::RecordOptions o;
  o.runner.max_steps = a.max_steps;
  o.image_size = a.image_size;
  o.dart_sigma = rng.uniform(0.f, a.dart);
  o.hold_steps =
      static_cast<int>(std::lround(rng.uniform(a.hold_s[0], a.hold_s[1]) * eval::kDemoRateHz));
  o.beta = a.beta;
  o.learner_mode = modes[static_cast<size_t>(rng.integer(0, static_cast<int>(modes.size()) - 1))];
  o.learner_name = a.dagger;
  o.round = a.round;
  o.index = index;
  o.seed = rng.next();
  return o;
}

// Flies the scene's flights that are not on disk yet; returns how they ended.
void collect_scene(SceneWork& w, const CollectArgs& a, eval::DemoWriter& writer, Progress& bar,
                   std::map<std::string, int>* ends) {
  std::unique_ptr<eval::Agent> learner;
  if (!a.dagger.empty())
    learner = agents::make_agent(a.learner, w.scene->scene, {.checkpoint = a.dagger});
  nav::ExpertAgent expert(&w.scene->scene.sdf, {}, &w.scene->grid());
  const std::vector<eval::GoalMode> modes = parse_modes(a.modes, "--modes");
  for (int i = 0; i < a.per_scene; ++i) {
    const std::string key = eval::flight_key(w.entry->id, a.round, i);
    if (writer.done(key)) {
      bar.step(key + " (on disk)");
      continue;
    }
    const eval::Flight flight = eval::record_flight(
        w.scene->scene, w.scene->renderer(), w.episodes.episodes[static_cast<size_t>(i)], expert,
        learner.get(), flight_options(a, w, i, modes));
    writer.write_flight(flight);
    ++(*ends)[std::string(eval::termination_name(flight.outcome.termination))];
    bar.step(key);
  }
}

void run_collect(const CollectArgs& a) {
  check_args(a);
  const std::vector<const scene::CatalogueEntry*> scenes = chosen_scenes(a);
  eval::DemoWriter writer(a.out, a.image_size, a.shard_flights);
  nav::SceneCache cache({.backend = render::parse_backend(a.renderer),
                         .threads = a.threads,
                         .capacity = 1});  // one scene at a time
  Progress bar("collect", scenes.size() * static_cast<size_t>(a.per_scene), 10);
  std::map<std::string, int> ends;
  for (const scene::CatalogueEntry* entry : scenes) {
    int have = 0;
    for (int i = 0; i < a.per_scene; ++i)
      have += writer.done(eval::flight_key(entry->id, a.round, i));
    if (have == a.per_scene) {
      for (int i = 0; i < have; ++i) bar.step(entry->id + " (on disk)");
      continue;
    }
    SceneWork w{entry, cache.get(entry->id), {}};
    try {
      w.episodes = scene_episodes(w, a);
    } catch (const core::InputError& e) {
      // A scene too cramped for episodes is reported; the other scenes are still collected.
      std::fprintf(stderr, "skytopia: %s\n", e.what());
      for (int i = 0; i < a.per_scene; ++i) bar.step(entry->id + " (no episodes)");
      continue;
    }
    collect_scene(w, a, writer, bar, &ends);
  }
  bar.finish();
  writer.close();
  std::string summary;
  for (const auto& [end, n] : ends)
    summary += (summary.empty() ? "" : ", ") + std::to_string(n) + " " + end;
  std::printf("%zu flights in %s; this run flew %s\n", writer.size(), a.out.c_str(),
              summary.empty() ? "none" : summary.c_str());
}

}  // namespace

void add_collect_command(CLI::App& app) {
  static CollectArgs ca;
  CLI::App* c = app.add_subcommand(
      "collect",
      "Record training flights at 50 Hz on train scenes into shards: the expert with DART noise, "
      "or a DAgger round of a learner that the expert labels (resumable)");
  c->add_option("--split", ca.split, "Scene split: train (OOD scenes are never collected)")
      ->capture_default_str();
  c->add_option("--per-scene", ca.per_scene,
                "Flights per scene (every flight is kept, with how it ended)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  c->add_option("--out", ca.out, "Demonstration folder (created, or resumed)")->required();
  c->add_option("--scenes", ca.scenes, "Only these train scenes, comma-separated");
  c->add_option("--seed", ca.seed, "Episode and noise seed")->capture_default_str();
  c->add_option("--difficulty", ca.difficulty, "Episodes: easy, medium, hard or any")
      ->capture_default_str();
  c->add_option("--image-size", ca.image_size,
                "Stored view size S (the policy's input): the 256² render area-averaged to S²")
      ->check(CLI::Range(8, 256))
      ->capture_default_str();
  c->add_option("--dart", ca.dart,
                "DART: each flight's executed command is the expert's plus noise of a std drawn "
                "from [0, DART] (m/s and rad/s); the label stays the clean command")
      ->check(CLI::Range(0.f, 2.f))
      ->capture_default_str();
  c->add_option("--hold", ca.hold_s,
                "MIN,MAX: seconds flown on after arrival, drawn per flight (stop examples)")
      ->delimiter(',')
      ->expected(2)
      ->capture_default_str();
  c->add_option("--round", ca.round, "0: the expert's flights; N >= 1: DAgger round N")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  c->add_option("--dagger", ca.dagger,
                "A DAgger round: fly this checkpoint, mixed chunk by chunk with the expert by "
                "--beta; the expert labels every state");
  c->add_option("--learner", ca.learner, "The --dagger checkpoint's agent (its method)")
      ->capture_default_str();
  c->add_option("--beta", ca.beta, "P(the expert flies a chunk) in a DAgger round")
      ->check(CLI::Range(0.f, 1.f))
      ->capture_default_str();
  c->add_option("--modes", ca.modes, "Goal modes the learner is flown in, drawn per flight")
      ->capture_default_str();
  c->add_option("--max-steps", ca.max_steps, "Control steps before a flight times out")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  c->add_option("--shard-flights", ca.shard_flights,
                "Flights per shard: an interrupted run flies at most this many again")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  c->add_option("--renderer", ca.renderer, "auto, cpu or gl")->capture_default_str();
  c->add_option("--threads", ca.threads, "CPU renderer threads (0: all cores)")
      ->check(CLI::Range(0, 256));
  c->callback([] { run_collect(ca); });
}

}  // namespace skytopia::server::cli
