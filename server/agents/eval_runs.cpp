#include "server/agents/eval_runs.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"
#include "engine/eval/perturbation.h"
#include "server/dds/dds.h"
#include "server/dds/remote_vehicle.h"

namespace skytopia::server::agents {

namespace fs = std::filesystem;
using nlohmann::json;

eval::RunnerOptions runner_options(const RunSettings& s) {
  eval::RunnerOptions o;
  if (s.max_steps < 1 || s.max_steps > 1000000)
    throw core::InputError("--max-steps", std::to_string(s.max_steps) + " is not in 1-1000000");
  o.max_steps = s.max_steps;
  const auto perturbation = eval::parse_perturbation(s.perturbation);
  if (!perturbation)
    throw core::InputError("--perturb",
                           "'" + s.perturbation + "' is not none, illumination, noise or blur");
  o.perturbation = *perturbation;
  if (s.limits == "deployment")
    o.limits = physics::CommandLimits::deployment();
  else if (s.limits != "expert")
    throw core::InputError("--limits", "'" + s.limits + "' is not expert or deployment");
  return o;
}

std::string format_settings(const RunSettings& s) {
  return json{{"max_steps", s.max_steps},
              {"perturbation", s.perturbation},
              {"limits", s.limits},
              {"renderer", s.renderer},
              {"threads", s.threads}}
      .dump();
}

RunSettings parse_settings(const std::string& text, const std::string& source) {
  const json j = core::parse_json(text, source);
  RunSettings s;
  try {
    s.max_steps = j.at("max_steps").get<int>();
    s.perturbation = j.at("perturbation").get<std::string>();
    s.limits = j.at("limits").get<std::string>();
    s.renderer = j.at("renderer").get<std::string>();
    s.threads = j.at("threads").get<int>();
  } catch (const json::exception& e) {
    throw core::InputError(source, std::string("bad run settings: ") + e.what());
  }
  if (s.threads < 0 || s.threads > 256)
    throw core::InputError(source, "threads " + std::to_string(s.threads) + " is not in 0-256");
  runner_options(s);  // checks the rest
  return s;
}

RunCache::RunCache(RunSettings settings)
    : settings_(std::move(settings)),
      options_(runner_options(settings_)),
      scenes_({.backend = render::parse_backend(settings_.renderer),
               .threads = settings_.threads,
               .capacity = 4}) {}

RunCache::~RunCache() = default;

std::shared_ptr<nav::CachedScene> RunCache::load(const eval::Episode& episode) {
  try {
    return scenes_.get(episode.scene_id);
  } catch (const core::InputError& e) {
    throw core::InputError("episode " + episode.episode_id, e.what());
  }
}

std::unique_ptr<eval::Agent> RunCache::agent(const RunSpec& run) {
  return make_agent(run.agent, load(run.episode)->scene, run.overrides);
}

eval::EpisodeResult RunCache::fly(const RunSpec& run, eval::Agent& agent) {
  const std::shared_ptr<nav::CachedScene> s = load(run.episode);
  eval::EpisodeRunner runner(s->scene, agent.uses_images() ? &s->renderer() : nullptr, options_);
  if (!participant_) return runner.run(run.episode, agent, run.mode, run.seed);
  dds::RemoteVehicle vehicle(
      *participant_, s->scene,
      {.name = vehicle_, .params = options_.vehicle, .limits = options_.limits});
  return runner.run(run.episode, agent, run.mode, run.seed, {}, &vehicle);
}

void RunCache::use_remote_vehicle(const std::string& name, int domain) {
  dds::check_name(name, "--vehicle");
  participant_ = std::make_unique<dds::Participant>(dds::ParticipantOptions{.domain = domain});
  vehicle_ = name;
}

std::string result_path(const std::string& out, const eval::EpisodeResult& r) {
  std::string name = r.episode_id;
  for (char& c : name)
    if (c == '/' || c == '\\' || c == ' ') c = '_';
  return (fs::path(out) / "episodes" / r.agent / std::string(eval::goal_mode_name(r.mode)) /
          ("seed" + std::to_string(r.seed)) / (name + ".json"))
      .string();
}

}  // namespace skytopia::server::agents
