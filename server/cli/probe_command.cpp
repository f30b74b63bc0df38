#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "engine/core/error.h"
#include "engine/eval/demonstrations.h"
#include "engine/eval/episode_runner.h"
#include "engine/render/renderer.h"
#include "engine/scene/scene_folder.h"
#include "engine/scene/scene_generator.h"
#include "policy/depth_training.h"
#include "policy/probes.h"
#include "server/cli/args.h"
#include "server/cli/commands.h"
#include "server/cli/progress.h"

namespace skytopia::server::cli {
namespace {

struct ProbeArgs {
  std::string checkpoint;
  std::string data;
  int image_size = 64;
  int windows = 3000;
  int mlp_steps = 400;
  uint64_t seed = 0;
  std::string encoder;
  bool depth = false;
  std::string renderer = "auto";
  int splits = 1;
  bool goals = false;
  bool ceiling = false;
  bool depth_rule = false;
  std::string labels = "expert";
};

// The depth probe's targets: each window's view rendered again from its scene at the recorded
// pose, with the collector's camera, at the policy's resolution. Windows come in flight order,
// which is scene order, so one scene is held at a time.
class SceneDepth {
 public:
  SceneDepth(const std::vector<eval::FlightInfo>& flights, const policy::DemoDataset& data,
             int image_size, render::Backend backend, int windows)
      : flights_(flights),
        data_(data),
        size_(image_size),
        renderer_(render::make_renderer(backend)),
        bar_("depth", windows, 10.0) {}
  ~SceneDepth() { bar_.finish(); }

  std::vector<float> operator()(int flight, int step, int grid) {
    const std::string& id = flights_[flight].scene_id;
    if (id != scene_id_) {
      const scene::Scene s =
          scene::load_scene(scene::scene_dir(id), scene::kSpecOnly | scene::kGaussians);
      renderer_->set_cloud(s.gaussians, s.spec.transform);
      scene_id_ = id;
    }
    bar_.step(id);
    const eval::FlightSteps& rows = data_.flight_steps(flight);
    constexpr int x = eval::demo_column("x"), qw = eval::demo_column("qw");
    const Eigen::Vector3f position(rows.at(step, x), rows.at(step, x + 1), rows.at(step, x + 2));
    const Eigen::Quaternionf attitude(rows.at(step, qw), rows.at(step, qw + 1),
                                      rows.at(step, qw + 2), rows.at(step, qw + 3));
    const eval::RunnerOptions runner;  // the camera and mount that recorded the frames
    // The same field of view at the policy's resolution.
    const float hfov_deg =
        2 * std::atan(runner.camera.tan_half_fov_x()) * 180 / static_cast<float>(M_PI);
    const render::Intrinsics k = render::Intrinsics::from_fov(hfov_deg, size_, size_);
    const render::Frame f = renderer_->render(
        render::Camera::from_body(k, position, attitude.normalized(), runner.mount),
        {.depth = true});
    // Mean log depth per cell; nothing drawn (open sky) counts as the far limit.
    constexpr float kNear = 0.1f, kFar = 50.f;
    const int cell = size_ / grid;
    std::vector<float> out(static_cast<size_t>(grid) * grid, 0.f);
    for (int v = 0; v < size_; ++v)
      for (int u = 0; u < size_; ++u) {
        const float d = f.depth[static_cast<size_t>(v) * size_ + u];
        out[(v / cell) * grid + u / cell] += std::log(d > 0 ? std::clamp(d, kNear, kFar) : kFar);
      }
    for (float& x : out) x /= static_cast<float>(cell * cell);
    return out;
  }

 private:
  const std::vector<eval::FlightInfo>& flights_;
  const policy::DemoDataset& data_;
  int size_;
  std::unique_ptr<render::Renderer> renderer_;
  std::string scene_id_;
  Progress bar_;  // per window: the probes skip a few, so it may stop short of its total
};

void print_ceiling(const ProbeArgs& a, const policy::CeilingScores& c) {
  std::printf(
      "ceiling probe on %s (%s labels): %d training and %d held-out windows (every fifth "
      "flight), a 2-layer MLP from privileged inputs\n"
      "score: 1 - l1 / l1 of the training mean (0: the mean, 1: exact)\n\n"
      "| input | the expert's chunk | its residual over goal-follower |\n|---|---:|---:|\n",
      a.data.c_str(), a.labels.c_str(), c.train_windows, c.test_windows);
  for (const policy::CeilingRow& r : c.rows)
    std::printf("| %s | %.3f | %.3f |\n", r.input.c_str(), r.chunk, r.residual);
}

// A depth net is probed on the flights of the scenes it was not trained on.
std::vector<eval::FlightInfo> held_out(const ProbeArgs& a,
                                       const std::vector<eval::FlightInfo>& flights) {
  const std::vector<std::string> scenes = policy::read_depth_meta(a.checkpoint).val_scenes;
  std::vector<eval::FlightInfo> out;
  for (const eval::FlightInfo& f : flights)
    if (std::find(scenes.begin(), scenes.end(), f.scene_id) != scenes.end()) out.push_back(f);
  if (out.empty())
    throw core::InputError(a.data, "has no flights in the scenes the depth net held out");
  std::printf("the depth net's held-out scenes: %zu flights\n", out.size());
  return out;
}

void run_probe(const ProbeArgs& a) {
  if (a.checkpoint.empty() && !a.ceiling)
    throw core::InputError("--checkpoint", "is required, except with --ceiling alone");
  const render::Backend backend = render::parse_backend(a.renderer);  // before the slow loading
  std::vector<eval::FlightInfo> flights = eval::list_flights(a.data);
  if (flights.empty()) throw core::InputError(a.data, "holds no demonstrations");
  if (a.depth_rule && policy::is_depth_net_file(a.checkpoint)) flights = held_out(a, flights);
  Progress bar("loading", flights.size(), 5.0);
  const policy::DemoDataset data(
      flights, a.image_size, [&](const eval::FlightInfo& f) { bar.step(f.episode_id); },
      {.depth = a.ceiling || a.depth_rule,
       .reactive_labels = a.labels == "reactive" || a.depth_rule,
       .subgoal_distance = policy::probe_subgoal_distance(a.checkpoint)});
  bar.finish();
  if (a.ceiling) {
    print_ceiling(a, policy::ceiling_probe(
                         data, {.windows = a.windows, .mlp_steps = a.mlp_steps, .seed = a.seed}));
    if (a.checkpoint.empty()) return;
    std::printf("\n");
  }
  if (a.depth_rule) {
    const policy::DepthRuleScores d = policy::depth_rule_probe(a.checkpoint, data, a.windows);
    std::printf(
        "depth-rule probe of %s on %s: %d windows, the reactive rule on the predicted depth "
        "against the rule on the true depth\nscore: 1 - l1 / l1 of the windows' mean command\n\n"
        "| the rule's depth | with the goal | goal-free |\n|---|---:|---:|\n"
        "| predicted | %.3f | %.3f |\n| none (an empty view) | %.3f | %.3f |\n"
        "| the true depth (a check of the probe) | %.3f | %.3f |\n",
        a.checkpoint.c_str(), a.data.c_str(), d.windows, d.predicted, d.predicted_free, d.open,
        d.open_free, d.truth, d.truth_free);
    return;
  }
  if (a.goals) {
    const policy::GoalProbeScores g = policy::goal_probe(a.checkpoint, data, a.windows, a.seed);
    std::printf(
        "goal-input probe of %s on %s: %d windows, the deployed chunk against the "
        "expert's\nscore: 1 - l1 / l1 of the windows' mean chunk (0: the mean, 1: exact)\n\n",
        a.checkpoint.c_str(), a.data.c_str(), g.windows);
    std::printf("| goal input | score |\n|---|---:|\n");
    std::printf("| goal vector (point goal) | %.3f |\n", g.point);
    std::printf("| the view 2 s ahead (image goal) | %.3f |\n", g.image);
    std::printf("| another flight's view (image goal, unrelated) | %.3f |\n", g.unrelated);
    std::printf("| none (goal-free) | %.3f |\n", g.none);
    std::printf("| goal vector, another flight's current view (blind) | %.3f |\n\n", g.blind);
    if (g.goal_pose) {
      std::printf(
          "goal-pose head G_chi locating the view 2 s ahead: mean absolute error (x, y in 4 m, "
          "yaw in pi rad)\n\n| G_chi given | error |\n|---|---:|\n");
      std::printf("| the view 2 s ahead | %.3f |\n", g.goal_pose->image);
      std::printf("| another flight's view | %.3f |\n", g.goal_pose->unrelated);
      std::printf("| nothing: the windows' median pose | %.3f |\n\n", g.goal_pose->median);
    }
    std::fflush(stdout);
    if (g.deployed) {
      std::printf("(a deployed checkpoint has no f_phi: the other probes need the full one)\n");
      return;
    }
  }
  std::unique_ptr<SceneDepth> depth;
  if (a.depth)
    depth = std::make_unique<SceneDepth>(flights, data, a.image_size, backend, a.windows);
  policy::ProbeOptions options{.windows = a.windows,
                               .mlp_steps = a.mlp_steps,
                               .seed = a.seed,
                               .encoder = a.encoder,
                               .splits = a.splits};
  if (depth)
    options.depth = [&](int flight, int step, int grid) { return (*depth)(flight, step, grid); };
  const policy::ProbeReport r = policy::run_probes(a.checkpoint, data, options);
  depth.reset();  // ends its progress bar before the report
  if (!a.encoder.empty()) std::printf("f_phi from %s\n", a.encoder.c_str());
  if (r.splits == 1)
    std::printf("probes of %s on %s: %d training and %d held-out windows (every fifth flight)\n",
                a.checkpoint.c_str(), a.data.c_str(), r.train_windows, r.test_windows);
  else
    std::printf(
        "probes of %s on %s: %d windows, %d splits (split i holds out the flights i modulo %d); "
        "mean ± standard deviation over the splits\n",
        a.checkpoint.c_str(), a.data.c_str(), r.windows, r.splits, r.splits);
  std::printf("score: 1 - l1 / l1 of the training mean (0: the mean, 1: exact)\n\n");
  // One table row: the score, and its spread when there are splits.
  auto row = [&](const char* name, double mean, double sd) {
    if (r.splits == 1)
      std::printf("| %s | %.3f |\n", name, mean);
    else
      std::printf("| %s | %.3f ± %.3f |\n", name, mean, sd);
  };
  const policy::ProbeScores &m = r.mean, &sd = r.sd;
  std::printf("| shortcut probe input (frozen f_phi, pooled) | score |\n|---|---:|\n");
  row("(h_k, h_k+1)", m.aligned, sd.aligned);
  row("h_k alone", m.alone, sd.alone);
  row("(h_k, unrelated h_k'+1)", m.unrelated, sd.unrelated);
  row("ceiling: true velocities at both states", m.ceiling, sd.ceiling);
  row("classical optical flow between the states' first frames", m.flow, sd.flow);
  std::printf("\n| displacement probe (linear, backbone z^c, next 0.5 s) | score |\n|---|---:|\n");
  const char* axes[] = {"forward", "left", "yaw"};
  for (int d = 0; d < 3; ++d) row(axes[d], m.displacement_axes[d], sd.displacement_axes[d]);
  row("mean", m.displacement, sd.displacement);
  if (r.has_depth) {
    std::printf("\n| depth probe (linear per cell, log depth of the view) | score |\n|---|---:|\n");
    row("backbone view tokens", m.depth, sd.depth);
    row("the cell's pixels", m.depth_pixels, sd.depth_pixels);
  }
}

}  // namespace

void add_probe_command(CLI::App& app) {
  static ProbeArgs pa;
  CLI::App* p = app.add_subcommand(
      "probe",
      "Shortcut, displacement and (--depth) depth probes of a trained policy's frozen features");
  p->add_option("--checkpoint", pa.checkpoint,
                "A full checkpoint (RUN/checkpoint.pt), or a deployed one with --goals; not "
                "needed with --ceiling");
  p->add_option("--data", pa.data, "Demonstration folder")->required();
  p->add_option("--image-size", pa.image_size, "The checkpoint's image size")
      ->check(CLI::Range(16, 256))
      ->capture_default_str();
  p->add_option("--windows", pa.windows, "Windows drawn from the demonstrations")
      ->check(CLI::Range(20, 1000000))
      ->capture_default_str();
  p->add_option("--mlp-steps", pa.mlp_steps,
                "Adam steps of the MLP probes (the shortcut and ceiling probes)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  p->add_option("--seed", pa.seed, "Probe seed")->capture_default_str();
  p->add_option("--encoder", pa.encoder,
                "Probe this pretrained f_phi (pretrain-encoder) in place of the checkpoint's");
  p->add_option("--splits", pa.splits,
                "Fit every probe this many times, split i holding out the flights i modulo N, "
                "and give the mean and spread (1: every fifth flight held out)")
      ->check(CLI::Range(1, 10))
      ->capture_default_str();
  p->add_flag("--depth", pa.depth,
              "Also the depth probe: renders each window's depth from its scene (slower)");
  p->add_flag("--goals", pa.goals,
              "First the goal-input probe: how well the deployed chunk matches the expert's with "
              "each goal input (works on a deployed checkpoint too, which has only this probe)");
  p->add_flag("--ceiling", pa.ceiling,
              "First the ceiling probe, which needs no policy: how much of the expert's chunk an "
              "MLP explains from the goal vector, the motion, the view's true depth or its pixels");
  p->add_flag(
      "--depth-rule", pa.depth_rule,
      "Only the depth-rule probe of a depth net (train-depth, on its held-out scenes) or of "
      "a full checkpoint that trained D_delta: the reactive agent's rule on the predicted "
      "depth against the rule on the true depth");
  p->add_option("--labels", pa.labels,
                "The chunk the probes score against: the recorded expert's, or the reactive depth "
                "agent's (train.labels of the checkpoint)")
      ->check(CLI::IsMember({"expert", "reactive"}))
      ->capture_default_str();
  p->add_option("--renderer", pa.renderer, "Renderer for --depth: auto, cpu or gl")
      ->capture_default_str();
  p->callback([] { run_probe(pa); });
}

}  // namespace skytopia::server::cli
