// One episode run of an evaluation, flown the same way wherever it runs: by `skytopia eval` itself
// or by a `skytopia worker` that took it as a job over DDS. Equal inputs give equal results, bit
// for bit, because both go through RunCache::fly with a fresh agent per run.
//
//   agents::RunSettings settings{.max_steps = 3000, .perturbation = "none"};
//   agents::RunCache cache(settings);
//   cache.load(episode);                    // throws for an unknown scene
//   agents::RunSpec run{episode, "expert", {}, eval::GoalMode::kPoint, 0};
//   eval::EpisodeResult r = cache.fly(run, *cache.agent(run));
#pragma once

#include <memory>
#include <string>

#include "engine/eval/episode.h"
#include "engine/eval/episode_runner.h"
#include "engine/nav/scene_cache.h"
#include "server/agents/agents.h"

namespace skytopia::server::dds {
class Participant;
}

namespace skytopia::server::agents {

/// How the runs of an evaluation are flown: eval's flags, as text so they travel in jobs.
struct RunSettings {
  int max_steps = eval::kMaxSteps;
  std::string perturbation = "none";  ///< none, illumination, noise or blur
  std::string limits = "expert";      ///< expert or deployment
  std::string renderer = "auto";      ///< auto, cpu or gl
  int threads = 0;                    ///< CPU renderer threads (0: all cores)
};

/// Throws core::InputError naming the flag (--perturb, --limits, --max-steps) that is wrong.
eval::RunnerOptions runner_options(const RunSettings& s);
std::string format_settings(const RunSettings& s);
/// Throws core::InputError naming `source` when the JSON is malformed or a value is wrong.
RunSettings parse_settings(const std::string& json, const std::string& source);

struct RunSpec {
  eval::Episode episode;
  std::string agent;
  AgentOverrides overrides;
  eval::GoalMode mode = eval::GoalMode::kPoint;
  uint64_t seed = 0;
};

/// What the runs of an evaluation share: the scenes (a nav::SceneCache, each scene with its
/// renderer) and, when set, the DDS vehicle they fly.
class RunCache {
 public:
  explicit RunCache(RunSettings settings);
  ~RunCache();
  /// Loads a scene (generated first when it is a catalogue scene not yet in the cache). Throws
  /// core::InputError naming the episode when the scene is unknown or unreadable.
  std::shared_ptr<nav::CachedScene> load(const eval::Episode& episode);
  /// A fresh agent for the run, in its (loaded) scene. Throws core::InputError naming --agent or
  /// the checkpoint when they are wrong: that stops an evaluation, unlike a bad episode.
  std::unique_ptr<eval::Agent> agent(const RunSpec& run);
  /// Flies one run with `agent`, fresh from agent(run). Throws core::InputError for a bad
  /// episode, or a remote vehicle that does not answer.
  eval::EpisodeResult fly(const RunSpec& run, eval::Agent& agent);
  /// From now on, fly the DDS vehicle `name` (a sim-node) on `domain` instead of simulating one.
  void use_remote_vehicle(const std::string& name, int domain);

 private:
  std::unique_ptr<dds::Participant> participant_;
  std::string vehicle_;
  RunSettings settings_;
  eval::RunnerOptions options_;
  nav::SceneCache scenes_;
};

/// Where eval writes a run's result: OUT/episodes/AGENT/MODE/seedK/EPISODE.json.
std::string result_path(const std::string& out, const eval::EpisodeResult& r);

}  // namespace skytopia::server::agents
