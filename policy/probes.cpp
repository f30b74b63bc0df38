#include "policy/probes.h"

#include <array>
#include <cmath>
#include <functional>

#include "engine/core/error.h"
#include "policy/checkpoint.h"
#include "policy/deployed.h"
#include "policy/model.h"
#include "policy/objective.h"
#include "policy/optical_flow.h"
#include "policy/reactive_labels.h"

namespace skytopia::policy {
namespace {

constexpr int kDisplacementSteps = 25;  // 0.5 s at 50 Hz
constexpr int kX = eval::demo_column("x"), kY = eval::demo_column("y");
constexpr int kYaw = eval::demo_column("yaw");
constexpr int kVelocityColumn = eval::demo_column("vx"), kVelocities = 6;  // vx vy vz wx wy wz

// 1 − ℓ1/ℓ1_mean of `predicted` against `target` [N, D], the mean taken from `train_target`.
double score(const torch::Tensor& predicted, const torch::Tensor& target,
             const torch::Tensor& train_target) {
  const torch::Tensor mean = train_target.mean(0, true);
  const double l1 = (predicted - target).abs().mean().item<double>();
  const double l1_mean = (mean - target).abs().mean().item<double>();
  return 1 - l1 / l1_mean;
}

double fit_mlp(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& x_test,
               const torch::Tensor& y_test, int steps) {
  torch::nn::Sequential mlp(torch::nn::Linear(x.size(1), 256), torch::nn::GELU(),
                            torch::nn::Linear(256, y.size(1)));
  torch::optim::Adam adam(mlp->parameters(), torch::optim::AdamOptions(1e-3));
  const torch::Tensor mu = x.mean(0, true), sd = x.std(0, true, true) + 1e-5;
  for (int i = 0; i < steps; ++i) {
    const torch::Tensor idx = torch::randint(x.size(0), {256}, torch::kLong);
    const torch::Tensor loss =
        (mlp->forward((x.index({idx}) - mu) / sd) - y.index({idx})).abs().mean();
    adam.zero_grad();
    loss.backward();
    adam.step();
  }
  torch::NoGradGuard no_grad;
  return score(mlp->forward((x_test - mu) / sd), y_test, y);
}

// Ridge regression on standardised features with a bias column: x [N, F] → y [N, D], then the
// prediction for x_test.
torch::Tensor ridge(const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& x_test,
                    double lambda) {
  const torch::Tensor mu = x.mean(0, true), sd = x.std(0, true, true) + 1e-5;
  auto design = [&](const torch::Tensor& t) {
    return torch::cat({(t - mu) / sd, torch::ones({t.size(0), 1})}, 1);
  };
  const torch::Tensor a = design(x);
  const torch::Tensor gram = a.t().mm(a) + lambda * a.size(0) * torch::eye(a.size(1));
  return design(x_test).mm(torch::linalg_solve(gram, a.t().mm(y)));
}

// [B, 3, S, S] → [B·(S/p)², 3·p²]: each cell's pixels, in the order of the backbone's tokens.
torch::Tensor cell_pixels(const torch::Tensor& view, int p) {
  const int64_t b = view.size(0), g = view.size(2) / p;
  return view.view({b, 3, g, p, g, p}).permute({0, 2, 4, 1, 3, 5}).reshape({b * g * g, 3 * p * p});
}

// The windows the probes fit on: examples spread evenly over the data that have the 0.5 s
// displacement ahead, with their targets.
struct Windows {
  Batch batch;
  std::vector<int> flight;    // each window's flight, which picks its fold
  std::vector<float> disp;    // [windows][3] forward, left, yaw over the next 0.5 s
  std::vector<float> motion;  // [windows·K][2·6] true velocities, for `ceiling`
  std::vector<float> depth;   // [windows·grid²] log depth, for the depth probe
};

Windows sample_windows(const DemoDataset& data, const Normalizer& norm, int grid,
                       const ProbeOptions& o) {
  Windows w;
  const size_t n = data.examples();
  for (int i = 0; i < o.windows; ++i) {
    const size_t e = static_cast<size_t>(i) * n / o.windows;
    const auto [flight, step] = data.example_at(e);
    const eval::FlightSteps& s = data.flight_steps(flight);
    if (step + kDisplacementSteps >= s.rows) continue;
    const float yaw = s.at(step, kYaw);
    const float dx = s.at(step + kDisplacementSteps, kX) - s.at(step, kX);
    const float dy = s.at(step + kDisplacementSteps, kY) - s.at(step, kY);
    const float turn = std::remainder(s.at(step + kDisplacementSteps, kYaw) - yaw, 2 * M_PI);
    w.disp.insert(w.disp.end(), {std::cos(yaw) * dx + std::sin(yaw) * dy,
                                 -std::sin(yaw) * dx + std::cos(yaw) * dy, turn});
    data.fill(e, false, false, 0, norm, &w.batch);
    w.flight.push_back(flight);
    for (int k = 0; k < kK; ++k)
      for (int t : {step + 2 * k, step + 2 * k + 2})
        for (int c = 0; c < kVelocities; ++c) w.motion.push_back(s.at(t, kVelocityColumn + c));
    if (o.depth) {
      const std::vector<float> d = o.depth(flight, step, grid);
      if (d.size() != static_cast<size_t>(grid * grid))
        throw core::InputError("depth probe", "the depth source gave " + std::to_string(d.size()) +
                                                  " cells, not " + std::to_string(grid * grid));
      w.depth.insert(w.depth.end(), d.begin(), d.end());
    }
  }
  if (w.batch.size == 0) throw core::InputError("--data", "too few windows for the probes");
  return w;
}

// The frozen features of every window, and their targets as tensors.
struct Features {
  torch::Tensor h_now, h_next, commands, control, flow, tokens, pixels;
  torch::Tensor disp, motion, depth;
};

torch::Tensor rows(std::vector<float>& v, int64_t width) {
  return torch::from_blob(v.data(), {int64_t(v.size()) / width, width}).clone();
}

Features features(SkytopiaModel& model, Windows& w, int patch, bool depth) {
  torch::NoGradGuard no_grad;
  BatchTensors t = to_tensors(w.batch);
  Features f;
  std::vector<torch::Tensor> now, next, control, flow, tokens;
  for (int64_t i = 0; i < t.view.size(0); i += 64) {  // in slices, to bound memory
    const int64_t j = std::min<int64_t>(i + 64, t.view.size(0));
    const torch::Tensor h = model->encoder(t.clip.slice(0, i, j)).mean(2);  // [b, 4, Dh]
    now.push_back(h.slice(1, 0, kK));
    next.push_back(h.slice(1, 1, kK + 1));
    const TransitionFrames frames = transition_frames(t.clip.slice(0, i, j));
    flow.push_back(global_flow(frames.from, frames.to));  // [b·K, kFlowFeatures]
    const torch::Tensor zero_state = torch::zeros_like(t.state.slice(0, i, j));
    const BackboneOutput z = model->backbone(t.view.slice(0, i, j), torch::Tensor(), zero_state,
                                             torch::zeros_like(t.modes.slice(0, i, j)));
    control.push_back(z.control.mean(1));
    if (depth) tokens.push_back(z.view.reshape({-1, z.view.size(2)}));  // [b·grid², D]
  }
  const int64_t dh = now[0].size(2);
  f.h_now = torch::cat(now).reshape({-1, dh});  // [b·K, Dh], transition-major per window
  f.h_next = torch::cat(next).reshape({-1, dh});
  f.commands = t.actions.slice(1, 0, 2 * kK).reshape({-1, 2 * ModelConfig::kActionDims});
  f.control = torch::cat(control);
  f.flow = torch::cat(flow);
  if (depth) {  // only for the depth probe: they are large
    f.tokens = torch::cat(tokens);
    f.pixels = cell_pixels(t.view, patch);
    f.depth = rows(w.depth, 1);
  }
  f.disp = rows(w.disp, 3);
  f.motion = rows(w.motion, 2 * kVelocities);
  return f;
}

// Which windows fold `fold` holds out: every fifth flight with one split, else flight mod S.
torch::Tensor held_out(const std::vector<int>& flights, int splits, int fold) {
  std::vector<uint8_t> out(flights.size());
  for (size_t w = 0; w < out.size(); ++w)
    out[w] = splits == 1 ? flights[w] % 5 == 0 : flights[w] % splits == fold;
  return torch::from_blob(out.data(), {int64_t(out.size())}, torch::kUInt8).to(torch::kBool);
}

// Every probe fitted on the windows of `train` and scored on those of `test`.
ProbeScores score_fold(const Features& all, const torch::Tensor& train, const torch::Tensor& test,
                       int grid, const ProbeOptions& o) {
  // The rows of the windows in `mask`, for a tensor with `per` rows a window.
  auto pick = [](const torch::Tensor& t, const torch::Tensor& mask, int64_t per) {
    return t.index({per == 1 ? mask : mask.repeat_interleave(per)});
  };
  auto tr = [&](const torch::Tensor& t, int64_t per) { return pick(t, train, per); };
  auto te = [&](const torch::Tensor& t, int64_t per) { return pick(t, test, per); };
  ProbeScores f;
  const torch::Tensor commands = tr(all.commands, kK), commands_test = te(all.commands, kK);
  const torch::Tensor now = tr(all.h_now, kK), now_test = te(all.h_now, kK);
  const torch::Tensor next = tr(all.h_next, kK), next_test = te(all.h_next, kK);
  auto shortcut = [&](const torch::Tensor& x, const torch::Tensor& x_test) {
    return fit_mlp(x, commands, x_test, commands_test, o.mlp_steps);
  };
  auto unrelated = [](const torch::Tensor& t) {
    return t.index({torch::randperm(t.size(0), torch::kLong)});
  };
  f.aligned = shortcut(torch::cat({now, next}, 1), torch::cat({now_test, next_test}, 1));
  f.alone = shortcut(torch::cat({now, torch::zeros_like(next)}, 1),
                     torch::cat({now_test, torch::zeros_like(next_test)}, 1));
  f.unrelated = shortcut(torch::cat({now, unrelated(next)}, 1),
                         torch::cat({now_test, unrelated(next_test)}, 1));
  f.ceiling = shortcut(tr(all.motion, kK), te(all.motion, kK));
  f.flow = shortcut(tr(all.flow, kK), te(all.flow, kK));

  const torch::Tensor y = tr(all.disp, 1), y_test = te(all.disp, 1);
  const torch::Tensor predicted = ridge(tr(all.control, 1), y, te(all.control, 1), o.ridge);
  for (int d = 0; d < 3; ++d)
    f.displacement_axes[d] = score(predicted.select(1, d).unsqueeze(1),
                                   y_test.select(1, d).unsqueeze(1), y.select(1, d).unsqueeze(1));
  f.displacement = (f.displacement_axes[0] + f.displacement_axes[1] + f.displacement_axes[2]) / 3;
  if (o.depth) {
    const int64_t cells = grid * grid;
    const torch::Tensor d = tr(all.depth, cells), d_test = te(all.depth, cells);
    f.depth = score(ridge(tr(all.tokens, cells), d, te(all.tokens, cells), o.ridge), d_test, d);
    f.depth_pixels =
        score(ridge(tr(all.pixels, cells), d, te(all.pixels, cells), o.ridge), d_test, d);
  }
  return f;
}

// Mean and (population) standard deviation of every score over the folds.
void summarize(std::vector<ProbeScores>& folds, ProbeReport* r) {
  auto fields = [](ProbeScores& s) {
    return std::array<double*, 11>{&s.aligned,
                                   &s.alone,
                                   &s.unrelated,
                                   &s.ceiling,
                                   &s.flow,
                                   &s.displacement,
                                   &s.displacement_axes[0],
                                   &s.displacement_axes[1],
                                   &s.displacement_axes[2],
                                   &s.depth,
                                   &s.depth_pixels};
  };
  const auto mean = fields(r->mean), sd = fields(r->sd);
  for (size_t k = 0; k < mean.size(); ++k) {
    double sum = 0, sum2 = 0;
    for (ProbeScores& f : folds) sum += *fields(f)[k];
    *mean[k] = sum / folds.size();
    for (ProbeScores& f : folds) sum2 += std::pow(*fields(f)[k] - *mean[k], 2);
    *sd[k] = std::sqrt(sum2 / folds.size());
  }
}

// The means of each channel over a grid × grid partition of channels-first planes
// [channels][size][size], appended channel-major, then row-major.
void cell_means(const float* planes, int channels, int size, int grid, std::vector<float>* out) {
  const int cell = size / grid;
  for (int c = 0; c < channels; ++c)
    for (int gy = 0; gy < grid; ++gy)
      for (int gx = 0; gx < grid; ++gx) {
        double sum = 0;
        for (int v = gy * cell; v < (gy + 1) * cell; ++v)
          for (int u = gx * cell; u < (gx + 1) * cell; ++u)
            sum += planes[(static_cast<size_t>(c) * size + v) * size + u];
        out->push_back(static_cast<float>(sum / (cell * cell)));
      }
}

// The nearest depth in each of `columns` bands of columns over the middle third of the rows of a
// [size][size] plane: the free space ahead at the drone's height, as a reactive rule reads it.
void depth_profile(const float* plane, int size, int columns, std::vector<float>* out) {
  const int width = size / columns;
  for (int c = 0; c < columns; ++c) {
    float nearest = 1.f;
    for (int v = size / 3; v < 2 * size / 3; ++v)
      for (int u = c * width; u < (c + 1) * width; ++u)
        nearest = std::min(nearest, plane[static_cast<size_t>(v) * size + u]);
    out->push_back(nearest);
  }
}

// The ceiling probe's privileged inputs and targets, one row a window.
struct CeilingWindows {
  static constexpr int kDepthGrid = 8, kPixelGrid = 16, kProfileColumns = 16;
  std::vector<int> flight;
  std::vector<float> goal, motion, depth, profile, pixels, chunk, residual;
};

CeilingWindows ceiling_windows(const DemoDataset& data, int windows) {
  const Normalizer raw = data.fit_normalizer(false), relative = data.fit_normalizer(true);
  CeilingWindows w;
  const size_t n = data.examples();
  const int size = data.image_size();
  for (int i = 0; i < windows; ++i) {
    const size_t e = static_cast<size_t>(i) * n / windows;
    Batch a, r;
    data.fill(e, true, false, 0, raw, &a);
    data.fill(e, true, false, 0, relative, &r);
    if (a.depth.empty())
      throw core::InputError("--data", "the ceiling probe needs the flights' depth planes");
    const auto [flight, step] = data.example_at(e);
    w.flight.push_back(flight);
    w.goal.insert(w.goal.end(), a.state.begin() + 6, a.state.begin() + 9);  // gx gy gz
    for (int c : {0, 1, 5})                                                 // vx vy wz
      w.motion.push_back(data.flight_steps(flight).at(step, kVelocityColumn + c));
    cell_means(a.depth.data(), 1, size, CeilingWindows::kDepthGrid, &w.depth);
    depth_profile(a.depth.data(), size, CeilingWindows::kProfileColumns, &w.profile);
    cell_means(a.view.data(), 3, size, CeilingWindows::kPixelGrid, &w.pixels);
    w.chunk.insert(w.chunk.end(), a.actions.begin(), a.actions.end());
    w.residual.insert(w.residual.end(), r.actions.begin(), r.actions.end());
  }
  return w;
}
}  // namespace

ProbeReport run_probes(const std::string& checkpoint, const DemoDataset& data,
                       const ProbeOptions& o) {
  const CheckpointMeta meta = read_meta(checkpoint);
  if (meta.deployed)
    throw core::InputError(checkpoint, "is a deployed checkpoint; probes need the full one");
  if (data.image_size() != meta.config.model.image_size)
    throw core::InputError(checkpoint,
                           "expects " + std::to_string(meta.config.model.image_size) + "² views");
  if (data.flights() < 10) throw core::InputError("--data", "probes need at least 10 flights");
  if (o.splits < 1 || o.splits > 10)
    throw core::InputError("--splits", "must be in [1, 10], not " + std::to_string(o.splits));
  torch::manual_seed(o.seed);
  SkytopiaModel model(meta.config.model);
  load_checkpoint(checkpoint, model);
  if (!o.encoder.empty()) load_encoder(o.encoder, model->encoder);
  model->eval();

  // The folds are chosen after the features, so that they are computed once.
  const int patch = meta.config.model.patch, grid = meta.config.model.image_size / patch;
  Windows windows = sample_windows(data, meta.normalizer, grid, o);
  const Features all = features(model, windows, patch, static_cast<bool>(o.depth));
  ProbeReport r;
  r.windows = windows.batch.size;
  r.splits = o.splits;
  r.has_depth = static_cast<bool>(o.depth);
  std::vector<ProbeScores> folds;
  for (int fold = 0; fold < o.splits; ++fold) {
    const torch::Tensor test = held_out(windows.flight, o.splits, fold);
    const int test_windows = test.sum().item<int>();
    if (test_windows == 0 || test_windows == r.windows)
      throw core::InputError("--data",
                             "too few flights for " + std::to_string(o.splits) + " probe splits");
    if (fold == 0) {
      r.train_windows = r.windows - test_windows;
      r.test_windows = test_windows;
    }
    folds.push_back(score_fold(all, test.logical_not(), test, grid, o));
  }
  summarize(folds, &r);
  return r;
}

float probe_subgoal_distance(const std::string& checkpoint) {
  if (checkpoint.empty() || is_depth_net_file(checkpoint)) return 0.f;
  return example_extras(read_meta(checkpoint).config).subgoal_distance;
}

GoalProbeScores goal_probe(const std::string& checkpoint, const DemoDataset& data, int windows,
                           uint64_t seed) {
  DeployedPolicy policy = DeployedPolicy::load(checkpoint);
  const Normalizer& norm = policy.normalizer();
  if (data.image_size() != policy.config().model.image_size)
    throw core::InputError(
        checkpoint, "expects " + std::to_string(policy.config().model.image_size) + "² views");
  if (data.extras().subgoal_distance != example_extras(policy.config()).subgoal_distance)
    throw core::InputError(checkpoint, "was trained on other goal vectors than the data shows");
  if (windows < 2) throw core::InputError("--windows", "the goal probe needs at least 2");
  torch::NoGradGuard no_grad;
  torch::manual_seed(seed);
  const torch::Tensor noise =
      torch::randn({windows, ModelConfig::kChunk, ModelConfig::kActionDims});
  const size_t n = data.examples();
  auto example = [&](int w) { return static_cast<size_t>(w % windows) * n / windows; };
  // Per goal input, every window's sampled chunk; and the expert's.
  enum { kPoint, kImage, kUnrelated, kNone, kBlind, kInputs };
  // The expert's chunk in each input's own units: the same for every input, except that a
  // residual model's labels are relative to the goal follower's command in that input's mode.
  std::vector<torch::Tensor> chunks[kInputs], expert[kInputs];
  // A full checkpoint that trained G_χ: where G_χ puts the goal view, from either goal view.
  const CheckpointMeta meta = read_meta(checkpoint);
  const bool goal_head = !meta.deployed && meta.config.train.lambda_goal > 0;
  SkytopiaModel full{nullptr};
  if (goal_head) {
    full = SkytopiaModel(meta.config.model);
    load_checkpoint(checkpoint, full);
    full->eval();
  }
  std::vector<torch::Tensor> located[2], goal_pose;
  for (int i = 0; i < windows; i += 64) {  // in slices, to bound memory
    const int j = std::min(i + 64, windows);
    Batch point, image, other, none;
    for (int w = i; w < j; ++w) {
      data.fill(example(w), true, false, 0, norm, &point);
      data.fill(example(w), false, true, DemoDataset::kFixedGoalAheadSteps, norm, &image);
      data.fill(example(w + windows / 2), false, true, DemoDataset::kFixedGoalAheadSteps, norm,
                &other);
      data.fill(example(w), false, false, 0, norm, &none);
    }
    const BatchTensors p = to_tensors(point), g = to_tensors(image), u = to_tensors(other),
                       z = to_tensors(none);
    const torch::Tensor eps = noise.slice(0, i, j);
    chunks[kPoint].push_back(policy.chunk(p.view, {}, p.state, p.modes, eps));
    chunks[kImage].push_back(policy.chunk(g.view, g.goal_view, g.state, g.modes, eps));
    chunks[kUnrelated].push_back(policy.chunk(g.view, u.goal_view, g.state, g.modes, eps));
    chunks[kNone].push_back(policy.chunk(z.view, {}, z.state, z.modes, eps));
    chunks[kBlind].push_back(policy.chunk(u.view, {}, p.state, p.modes, eps));
    for (int input : {kPoint, kBlind}) expert[input].push_back(p.actions);
    for (int input : {kImage, kUnrelated}) expert[input].push_back(g.actions);
    expert[kNone].push_back(z.actions);
    if (goal_head) {
      const torch::Tensor* goal_views[2] = {&g.goal_view, &u.goal_view};
      for (int k = 0; k < 2; ++k)
        located[k].push_back(
            full->goal_head(full->backbone(g.view, *goal_views[k], g.state, g.modes).control));
      goal_pose.push_back(g.goal_pose * goal_pose_units());
    }
  }
  auto scored = [&](int input) {
    const torch::Tensor target = torch::cat(expert[input]).flatten(1);
    return score(torch::cat(chunks[input]).flatten(1), target, target);
  };
  GoalProbeScores out{.windows = windows,
                      .deployed = meta.deployed,
                      .point = scored(kPoint),
                      .image = scored(kImage),
                      .unrelated = scored(kUnrelated),
                      .none = scored(kNone),
                      .blind = scored(kBlind),
                      .goal_pose = std::nullopt};
  if (goal_head) {
    const torch::Tensor truth = torch::cat(goal_pose);
    auto error = [&](const torch::Tensor& predicted) {
      return (predicted - truth).abs().mean().item<double>();
    };
    out.goal_pose = GoalProbeScores::GoalPoseErrors{
        .image = error(torch::cat(located[0])),
        .unrelated = error(torch::cat(located[1])),
        .median = error(std::get<0>(truth.median(0, true)).expand_as(truth))};
  }
  return out;
}

CeilingScores ceiling_probe(const DemoDataset& data, const ProbeOptions& o) {
  if (data.flights() < 10) throw core::InputError("--data", "probes need at least 10 flights");
  if (o.windows < 20) throw core::InputError("--windows", "the ceiling probe needs at least 20");
  if (data.image_size() % CeilingWindows::kPixelGrid != 0)
    throw core::InputError("--image-size", "the ceiling probe needs a multiple of 16");
  torch::manual_seed(o.seed);
  CeilingWindows w = ceiling_windows(data, o.windows);
  const torch::Tensor test = held_out(w.flight, 1, 0), train = test.logical_not();
  CeilingScores out{
      .train_windows = train.sum().item<int>(), .test_windows = test.sum().item<int>(), .rows = {}};
  if (out.train_windows == 0 || out.test_windows == 0)
    throw core::InputError("--data", "too few flights for the ceiling probe's held-out fifth");
  constexpr int kCells = CeilingWindows::kDepthGrid * CeilingWindows::kDepthGrid;
  constexpr int kPixels = 3 * CeilingWindows::kPixelGrid * CeilingWindows::kPixelGrid;
  constexpr int kChunkValues = ModelConfig::kChunk * ModelConfig::kActionDims;
  const torch::Tensor goal = rows(w.goal, 3), motion = rows(w.motion, 3);
  const torch::Tensor depth = rows(w.depth, kCells), pixels = rows(w.pixels, kPixels);
  const torch::Tensor profile = rows(w.profile, CeilingWindows::kProfileColumns);
  const torch::Tensor chunk = rows(w.chunk, kChunkValues);
  const torch::Tensor residual = rows(w.residual, kChunkValues);
  const std::pair<const char*, torch::Tensor> inputs[] = {
      {"goal vector", goal},
      {"goal vector, motion", torch::cat({goal, motion}, 1)},
      {"goal vector, true depth", torch::cat({goal, depth}, 1)},
      {"goal vector, true depth, motion", torch::cat({goal, depth, motion}, 1)},
      {"true depth alone", depth},
      {"goal vector, true depth profile", torch::cat({goal, profile}, 1)},
      {"goal vector, true depth profile, motion", torch::cat({goal, profile, motion}, 1)},
      {"goal vector, pixels", torch::cat({goal, pixels}, 1)},
      {"goal vector, pixels, motion", torch::cat({goal, pixels, motion}, 1)}};
  for (const auto& [name, x] : inputs) {
    auto fit = [&](const torch::Tensor& y) {
      return fit_mlp(x.index({train}), y.index({train}), x.index({test}), y.index({test}),
                     o.mlp_steps);
    };
    out.rows.push_back({.input = name, .chunk = fit(chunk), .residual = fit(residual)});
  }
  return out;
}

namespace {

// The reactive rule's first command at `step` of `flight` on a depth plane [S][S] in D_δ's units
// (log(1 + d) / log(1 + 25.5 m); 1 is the sky or farther), with or without the goal.
std::array<float, 3> rule_on(const DemoDataset& data, int flight, int step, const float* unit,
                             bool goal) {
  return reactive_label(depth_view_from_units(unit, data.image_size()), data.flight_steps(flight),
                        step, goal);
}

// [n, S, S] in D_δ's units for the examples at these indices.
using DepthPredictor = std::function<torch::Tensor(const std::vector<size_t>& examples)>;

DepthRuleScores rule_scores(const DemoDataset& data, int windows, const DepthPredictor& predict) {
  const Normalizer unit;  // actions in m/s and rad/s: the labels as they are
  const int size = data.image_size();
  // [0]: with the goal, [1]: goal-free
  std::vector<float> predicted[2], open[2], truth[2], labels[2];
  const std::vector<float> empty(static_cast<size_t>(size) * size, 1.f);
  const size_t n = data.examples();
  for (int i = 0; i < windows; i += 64) {  // in slices, to bound memory
    std::vector<size_t> examples;
    for (int w = i; w < std::min(i + 64, windows); ++w)
      examples.push_back(static_cast<size_t>(w) * n / windows);
    Batch l[2];
    for (size_t e : examples)
      for (int k = 0; k < 2; ++k) data.fill(e, k == 0, false, 0, unit, &l[k]);
    const torch::Tensor depth = predict(examples).contiguous();
    for (size_t w = 0; w < examples.size(); ++w) {
      const auto [flight, step] = data.example_at(examples[w]);
      const float* plane = depth[static_cast<int64_t>(w)].data_ptr<float>();
      const float* true_plane = l[0].depth.data() + w * size * size;
      for (int k = 0; k < 2; ++k) {
        const auto add = [&](std::vector<float>* to, const float* from) {
          const std::array<float, 3> c = rule_on(data, flight, step, from, k == 0);
          to->insert(to->end(), c.begin(), c.end());
        };
        const auto label = l[k].actions.begin() + w * ModelConfig::kChunk * 3;
        labels[k].insert(labels[k].end(), label, label + 3);
        add(&predicted[k], plane);
        add(&open[k], empty.data());
        add(&truth[k], true_plane);
      }
    }
  }
  auto scored = [&](std::vector<float>& commands, int k) {
    const torch::Tensor target = rows(labels[k], 3);
    return score(rows(commands, 3), target, target);
  };
  return {.windows = windows,
          .predicted = scored(predicted[0], 0),
          .open = scored(open[0], 0),
          .truth = scored(truth[0], 0),
          .predicted_free = scored(predicted[1], 1),
          .open_free = scored(open[1], 1),
          .truth_free = scored(truth[1], 1)};
}

DepthRuleScores depth_net_rule(const std::string& path, const DemoDataset& data, int windows) {
  DepthNet net = load_depth_net(path);
  const int size = net->config.image_size;
  if (data.image_size() != size)
    throw core::InputError(path, "expects " + std::to_string(size) + "² views");
  torch::NoGradGuard no_grad;
  return rule_scores(data, windows, [&](const std::vector<size_t>& examples) {
    Batch in;
    for (size_t e : examples) data.fill(e, false, false, 0, Normalizer{}, &in);
    return net(to_tensors(in).view);
  });
}

}  // namespace

DepthRuleScores depth_rule_probe(const std::string& checkpoint, const DemoDataset& data,
                                 int windows) {
  if (windows < 2) throw core::InputError("--windows", "the depth-rule probe needs at least 2");
  if (!data.extras().reactive_labels || !data.extras().depth)
    throw core::InputError("--data", "the depth-rule probe needs the reactive labels and depth");
  if (is_depth_net_file(checkpoint)) return depth_net_rule(checkpoint, data, windows);
  const CheckpointMeta meta = read_meta(checkpoint);
  if (meta.deployed || meta.config.train.lambda_depth <= 0)
    throw core::InputError(checkpoint,
                           "the depth-rule probe needs a depth-net file or a full checkpoint "
                           "that trained the depth head (train.lambda_depth > 0)");
  if (data.image_size() != meta.config.model.image_size)
    throw core::InputError(checkpoint,
                           "expects " + std::to_string(meta.config.model.image_size) + "² views");
  SkytopiaModel model(meta.config.model);
  load_checkpoint(checkpoint, model);
  model->eval();
  torch::NoGradGuard no_grad;
  return rule_scores(data, windows, [&](const std::vector<size_t>& examples) {
    Batch in;
    for (size_t e : examples) data.fill(e, true, false, 0, meta.normalizer, &in);
    const BatchTensors t = to_tensors(in);
    return model->depth_head(model->backbone(t.view, torch::Tensor(), t.state, t.modes).view);
  });
}

}  // namespace skytopia::policy
