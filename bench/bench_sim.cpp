// Simulator figures, one section each (physics and expert on one thread):
//   physics: physics steps per second of one drone (controller, motor lag, drag, the Bullet body)
//            with and without an SDF contact query per step, against a generated catalogue scene;
//            each figure is the best of a few rounds, since the cores may be shared.
//   expert:  the privileged expert on 100 point-goal episodes of the five OOD scenes (20 each,
//            sampled with seed 1): SR, SPL and the rest of Table 1's columns. Target: SR >= 95%,
//            SPL >= 0.9.
//   episodes: closed-loop expert episodes per minute on --scene, without rendering, rendering at
//            the policy-query rate (every 7 control steps) and at every step, with the default
//            renderer (all cores).
//
//   cmake --workflow --preset release && build/bench/bench_sim
//   build/bench/bench_sim --only physics --seconds 5 --scene urban-01
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/eval/episode_runner.h"
#include "engine/eval/metrics.h"
#include "engine/nav/episode_sampler.h"
#include "engine/nav/expert_agent.h"
#include "engine/physics/contact.h"
#include "engine/physics/quadrotor.h"
#include "engine/render/renderer.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/scene_generator.h"

namespace {

using namespace skytopia;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string scene_id = "indoor-07";
  double seconds = 2.0;
};

// The scene every section shares, generated in memory on first use.
class SceneCache {
 public:
  explicit SceneCache(const Options& options) : options_(options) {}
  const scene::Scene& get() {
    if (!scene_) {
      const scene::CatalogueEntry* entry = scene::find_scene(options_.scene_id);
      if (!entry) throw core::InputError("--scene", "no catalogue scene " + options_.scene_id);
      const auto t0 = Clock::now();
      scene_ = scene::generate_scene(*entry);
      const double s = std::chrono::duration<double>(Clock::now() - t0).count();
      const auto& d = scene_->sdf.dims();
      std::printf("scene    %s  generated in %.2f s, SDF %dx%dx%d at %.2f m\n",
                  options_.scene_id.c_str(), s, d.x(), d.y(), d.z(), scene_->sdf.voxel());
    }
    return *scene_;
  }

 private:
  const Options& options_;
  std::optional<scene::Scene> scene_;
};

// Calls `step(i)` with i = 0, 1, ... in batches until `seconds` of wall time have passed;
// returns steps per second.
template <typename Step>
double steps_per_second(double seconds, Step&& step) {
  constexpr long kBatch = 4096;
  long n = 0;
  const auto t0 = Clock::now();
  double elapsed = 0.0;
  do {
    for (long i = 0; i < kBatch; ++i) step(n + i);
    n += kBatch;
    elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  } while (elapsed < seconds);
  return static_cast<double>(n) / elapsed;
}

// The cores are shared, so each figure is the best of a few rounds, and the variants take turns
// within every round to see the same load.
constexpr int kRounds = 4;

// The grid node at mid flight altitude with the most clearance, so the weave below stays
// mostly in free space.
Eigen::Vector3f open_start(const scene::Scene& scene) {
  const scene::Sdf& sdf = scene.sdf;
  const float z = 0.5f * (scene.spec.flight_z_min + scene.spec.flight_z_max);
  const int k = std::clamp(static_cast<int>(std::lround((z - sdf.origin().z()) / sdf.voxel())), 0,
                           sdf.dims().z() - 1);
  Eigen::Vector3f best = scene.spec.bounds.center();
  float clearance = -std::numeric_limits<float>::infinity();
  for (int j = 0; j < sdf.dims().y(); ++j) {
    for (int i = 0; i < sdf.dims().x(); ++i) {
      if (sdf.at(i, j, k) > clearance && scene.spec.bounds.contains(sdf.node(i, j, k))) {
        clearance = sdf.at(i, j, k);
        best = sdf.node(i, j, k);
      }
    }
  }
  return best;
}

void bench_physics(const Options& options, SceneCache* cache) {
  const scene::Scene& scene = cache->get();
  const Eigen::Vector3f start = open_start(scene);

  // A new command every control step, as a policy gives them: slow sinusoids in speed and yaw
  // rate, so the drone weaves and turns through the scene. Precomputed, so the figure holds no
  // trigonometry of the bench's own.
  constexpr int kCommands = 4096;  // a power of two: the index wraps with a mask
  std::vector<physics::Command> commands(kCommands);
  for (int i = 0; i < kCommands; ++i) {
    const float t = static_cast<float>(i) * physics::kControlDt;
    commands[i] = {2.0f * std::sin(0.9f * t), 1.5f * std::sin(0.6f * t + 1.f),
                   0.8f * std::sin(0.4f * t)};
  }

  physics::Quadrotor drone(physics::QuadrotorParams{}, physics::CommandLimits::expert());
  const float radius = drone.params().radius;
  auto command_for = [&](long i) -> const physics::Command& {
    return commands[(i / physics::kPhysicsStepsPerControl) & (kCommands - 1)];
  };

  // As in an episode, a contact ends the flight and the drone starts again.
  long steps = 0, contacts = 0;
  auto fly_with_sdf = [&](long i) {
    if (i % physics::kPhysicsStepsPerControl == 0) drone.set_command(command_for(i));
    drone.step();
    ++steps;
    if (physics::check_contact(scene.sdf, scene.spec.bounds, drone.state().position, radius) !=
        physics::Contact::kNone) {
      ++contacts;
      drone.reset(start, 0.f);
    }
  };
  auto fly_bare = [&](long i) {
    if (i % physics::kPhysicsStepsPerControl == 0) drone.set_command(command_for(i));
    drone.step();
  };
  double with_sdf = 0.0, bare = 0.0;
  Eigen::Vector3f end = start;
  for (int round = 0; round < kRounds; ++round) {
    drone.reset(start, 0.f);
    with_sdf = std::max(with_sdf, steps_per_second(options.seconds / kRounds, fly_with_sdf));
    end = drone.state().position;
    drone.reset(start, 0.f);
    bare = std::max(bare, steps_per_second(options.seconds / kRounds, fly_bare));
  }

  std::printf("physics  steps/s  %9.0f  (controller + motor lag + drag + SDF query, 1 core)\n",
              with_sdf);
  std::printf("physics  steps/s  %9.0f  (Quadrotor::step alone, 1 core)\n", bare);
  // Printing what the loops computed keeps them from being optimised away.
  std::printf(
      "physics  one contact per %.0f steps (the drone restarts at (%.2f, %.2f, %.2f)); "
      "last at (%.2f, %.2f, %.2f)\n",
      static_cast<double>(steps) / static_cast<double>(std::max(contacts, 1L)), start.x(),
      start.y(), start.z(), end.x(), end.y(), end.z());
}

void print_summary(const char* label, const eval::Summary& s) {
  std::printf(
      "%s  episodes %d  SR %.1f%%  SPL %.3f  NE %.2f m  OS %.1f%%  CR %.1f%%  OB %.1f%%  TTS "
      "%.1f\n",
      label, s.episodes, s.sr, s.spl, s.ne, s.os, s.cr, s.ob, s.tts);
}

void bench_expert(const Options&, SceneCache*) {
  std::vector<eval::EpisodeOutcome> all;
  for (const scene::CatalogueEntry& entry : scene::catalogue()) {
    if (entry.split != scene::Split::kOod) continue;
    const scene::Scene s = scene::generate_scene(entry);
    nav::SamplerOptions o;
    o.count = 20;
    o.seed = 1;
    const eval::EpisodeSet set = nav::sample_episodes(s, o);
    eval::EpisodeRunner runner(s, nullptr);
    nav::ExpertAgent expert(&s.sdf);
    std::vector<eval::EpisodeOutcome> outcomes;
    for (const eval::Episode& e : set.episodes)
      outcomes.push_back(runner.run(e, expert, eval::GoalMode::kPoint, 0).outcome);
    const std::string label = "expert   " + entry.id;
    print_summary(label.c_str(), eval::summarize(outcomes));
    all.insert(all.end(), outcomes.begin(), outcomes.end());
  }
  const eval::Summary total = eval::summarize(all);
  print_summary("expert   OOD total", total);
  std::printf("expert   target SR >= 95%%, SPL >= 0.9: %s\n",
              total.sr >= 95.0 && total.spl >= 0.9 ? "met" : "NOT met");
}

void bench_episodes(const Options&, SceneCache* cache) {
  const scene::Scene& s = cache->get();
  nav::SamplerOptions o;
  o.count = 4;
  o.seed = 2;
  const eval::EpisodeSet set = nav::sample_episodes(s, o);
  std::unique_ptr<render::Renderer> renderer = render::make_renderer(render::Backend::kAuto);
  renderer->set_cloud(s.gaussians, s.spec.transform);
  for (const int every : {0, eval::kChunkSize, 1}) {
    eval::RunnerOptions ro;
    ro.render_every = every;
    eval::EpisodeRunner runner(s, every ? renderer.get() : nullptr, ro);
    nav::ExpertAgent expert(&s.sdf);
    // Without rendering an episode takes well under a millisecond, so the set is flown again
    // until the figure covers at least a second.
    long steps = 0, episodes = 0;
    const auto t0 = Clock::now();
    double seconds = 0.0;
    do {
      for (const eval::Episode& e : set.episodes)
        steps += runner.run(e, expert, eval::GoalMode::kPoint, 0).outcome.steps, ++episodes;
      seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    } while (every == 0 && seconds < 1.0);
    const char* what = every == 0   ? "no rendering"
                       : every == 1 ? "render every step"
                                    : "render every 7 steps";
    std::printf(
        "episodes %-22s %9.1f episodes/min  %9.0f control steps/s  (%ld episodes, "
        "%.0f steps each, %s renderer)\n",
        what, 60.0 * static_cast<double>(episodes) / seconds, static_cast<double>(steps) / seconds,
        episodes, static_cast<double>(steps) / static_cast<double>(episodes),
        renderer->name().c_str());
  }
}

struct Section {
  const char* name;
  std::function<void(const Options&, SceneCache*)> run;
};

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(item);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<Section> sections = {
      {"physics", bench_physics},
      {"expert", bench_expert},
      {"episodes", bench_episodes},
  };

  CLI::App app{"Simulator benchmarks: physics steps, expert SR/SPL, closed-loop episodes."};
  Options options;
  std::string only;
  std::string names;
  for (const Section& s : sections) names += (names.empty() ? "" : ", ") + std::string(s.name);
  app.add_option("--only", only, "comma-separated sections to run (" + names + "); default all");
  app.add_option("--scene", options.scene_id, "catalogue scene to generate for the SDF")
      ->capture_default_str();
  app.add_option("--seconds", options.seconds, "wall time per figure")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);

  const std::vector<std::string> wanted = split(only);
  for (const std::string& w : wanted) {
    bool known = false;
    for (const Section& s : sections) known = known || w == s.name;
    if (!known) {
      std::fprintf(stderr, "--only: unknown section '%s' (expected %s)\n", w.c_str(),
                   names.c_str());
      return core::kExitBadInput;
    }
  }
  SceneCache cache(options);
  try {
    for (const Section& s : sections) {
      if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), s.name) == wanted.end())
        continue;
      s.run(options, &cache);
    }
  } catch (const core::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return core::kExitBadInput;
  }
  return core::kExitOk;
}
