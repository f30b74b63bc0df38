#include "server/collect_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/core/rng.h"
#include "engine/eval/demonstrations.h"
#include "engine/eval/episode_runner.h"
#include "engine/nav/episode_sampler.h"
#include "engine/nav/expert_agent.h"
#include "engine/render/image_io.h"
#include "engine/render/renderer.h"
#include "engine/scene/catalogue.h"
#include "server/progress.h"
#include "server/scene_args.h"

namespace skytopia::server {

namespace {

struct CollectArgs {
  std::string split = "train";
  int per_scene = 10;
  std::string out;
  std::string scenes;
  uint64_t seed = 0;
  std::string renderer = "auto";
  int threads = 0;
  int quality = 90;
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

// One expert flight of `episode` with a view at every control step.
eval::Flight fly(const scene::Scene& s, render::Renderer* renderer, const eval::Episode& episode,
                 int index, int quality) {
  eval::RunnerOptions options;
  options.render_every = 1;
  eval::EpisodeRunner runner(s, renderer, options);
  nav::ExpertAgent expert(&s.sdf);
  eval::Flight flight;
  flight.episode = episode;
  flight.index = index;
  physics::State before;
  before.position = episode.start_position;
  before.orientation =
      Eigen::Quaternionf(Eigen::AngleAxisf(episode.start_yaw, Eigen::Vector3f::UnitZ()));
  const auto record = [&](const eval::StepRecord& r) {
    std::array<float, eval::kDemoColumns> row{};
    row[0] = static_cast<float>(r.step - 1);
    std::copy(r.state_vector.begin(), r.state_vector.end(), row.begin() + 1);
    row[14] = r.command.vx;
    row[15] = r.command.vy;
    row[16] = r.command.yaw_rate;
    row[17] = before.position.x();
    row[18] = before.position.y();
    row[19] = before.position.z();
    row[20] = before.yaw();
    row[21] = episode.goal_position.x();
    row[22] = episode.goal_position.y();
    row[23] = episode.goal_position.z();
    flight.steps.push_back(row);
    SKY_DEMAND(r.frame != nullptr);
    flight.frames.push_back(render::encode_jpeg(*r.frame, quality));
    before = r.state;
    return true;
  };
  // Point-goal mode, so the recorded state carries the goal vector; training masks it itself.
  const eval::EpisodeResult result =
      runner.run(episode, expert, eval::GoalMode::kPoint, episode.seed, record);
  flight.outcome = result.outcome;
  const render::Camera goal_camera = render::Camera::from_body(
      options.camera, episode.goal_position,
      Eigen::Quaternionf(Eigen::AngleAxisf(episode.goal_yaw, Eigen::Vector3f::UnitZ())),
      options.mount);
  flight.goal_view = render::encode_jpeg(renderer->render(goal_camera), quality);
  return flight;
}

void run_collect(const CollectArgs& a) {
  const std::vector<const scene::CatalogueEntry*> scenes = chosen_scenes(a);
  eval::DemoWriter writer(a.out);
  std::unique_ptr<render::Renderer> renderer =
      render::make_renderer(render::parse_backend(a.renderer), a.threads);
  Progress bar("collect", scenes.size() * static_cast<size_t>(a.per_scene));
  int failed = 0;
  for (const scene::CatalogueEntry* entry : scenes) {
    int have = writer.flights(entry->id);
    for (int k = 0; k < std::min(have, a.per_scene); ++k) bar.step(entry->id + " (on disk)");
    if (have >= a.per_scene) continue;
    const scene::Scene s = scene::load_scene(scene_dir(entry->id));
    renderer->set_cloud(s.gaussians, s.spec.transform);
    // Candidates beyond the count stand in for flights the expert fails; the sampler is
    // sequential, so episode i is the same whatever the count, and a resumed run sees the same.
    nav::SamplerOptions o;
    o.count = 2 * a.per_scene + 4;
    o.seed = core::Rng(a.seed).fork(entry->seed).next();
    eval::EpisodeSet candidates;
    try {
      candidates = nav::sample_episodes(s, o);
    } catch (const core::InputError& e) {
      // A scene too cramped for episodes is reported; the other scenes are still collected.
      std::fprintf(stderr, "skytopia: %s\n", e.what());
      continue;
    }
    for (int i = 0; i < o.count && have < a.per_scene; ++i) {
      if (writer.done(entry->id, i)) continue;
      const eval::Episode& episode = candidates.episodes[static_cast<size_t>(i)];
      const eval::Flight flight = fly(s, renderer.get(), episode, i, a.quality);
      if (flight.outcome.termination == eval::Termination::kSuccess) {
        writer.write_flight(flight);
        ++have;
        bar.step(episode.episode_id);
      } else {
        writer.mark_failed(entry->id, i, eval::termination_name(flight.outcome.termination));
        ++failed;
      }
    }
    writer.write_manifest();
    if (have < a.per_scene)
      std::fprintf(stderr, "skytopia: %s: only %d of %d flights succeeded\n", entry->id.c_str(),
                   have, a.per_scene);
  }
  bar.finish();
  writer.write_manifest();
  std::printf("%zu flights in %s (%d expert failures skipped)\n", eval::list_flights(a.out).size(),
              a.out.c_str(), failed);
}

}  // namespace

void add_collect_command(CLI::App& app) {
  static CollectArgs ca;
  CLI::App* c = app.add_subcommand(
      "collect", "Record expert demonstrations at 50 Hz on train scenes (resumable)");
  c->add_option("--split", ca.split, "Scene split: train (OOD scenes are never collected)")
      ->capture_default_str();
  c->add_option("--per-scene", ca.per_scene, "Successful flights per scene")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  c->add_option("--out", ca.out, "Demonstration folder (created, or resumed)")->required();
  c->add_option("--scenes", ca.scenes, "Only these train scenes, comma-separated");
  c->add_option("--seed", ca.seed, "Episode sampling seed")->capture_default_str();
  c->add_option("--renderer", ca.renderer, "auto, cpu or gl")->capture_default_str();
  c->add_option("--threads", ca.threads, "CPU renderer threads (0: all cores)")
      ->check(CLI::Range(0, 256));
  c->add_option("--quality", ca.quality, "JPEG quality")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  c->callback([] { run_collect(ca); });
}

}  // namespace skytopia::server
