#include "policy/probes.h"

#include <cmath>

#include "engine/core/error.h"
#include "policy/checkpoint.h"
#include "policy/objective.h"
#include "policy/optical_flow.h"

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
  torch::manual_seed(o.seed);
  SkytopiaModel model(meta.config.model);
  load_checkpoint(checkpoint, model);
  if (!o.encoder.empty()) load_encoder(o.encoder, model->encoder);
  model->eval();

  // Windows spread evenly over the examples that have the 0.5 s displacement ahead; every fifth
  // flight is held out.
  Batch train_batch, test_batch;
  std::vector<std::array<float, 3>> train_disp, test_disp;
  std::vector<float> train_motion, test_motion;  // [windows·K][2·6] true velocities, for `ceiling`
  std::vector<float> train_depth, test_depth;    // [windows·grid²] log depth, for the depth probe
  const int grid = meta.config.model.image_size / meta.config.model.patch;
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
    const std::array<float, 3> d = {std::cos(yaw) * dx + std::sin(yaw) * dy,
                                    -std::sin(yaw) * dx + std::cos(yaw) * dy, turn};
    const bool test = flight % 5 == 0;
    data.fill(e, false, false, 0, meta.normalizer, test ? &test_batch : &train_batch);
    (test ? test_disp : train_disp).push_back(d);
    for (int k = 0; k < kK; ++k)
      for (int t : {step + 2 * k, step + 2 * k + 2})
        for (int c = 0; c < kVelocities; ++c)
          (test ? test_motion : train_motion).push_back(s.at(t, kVelocityColumn + c));
    if (o.depth) {
      const std::vector<float> d = o.depth(flight, step, grid);
      if (d.size() != static_cast<size_t>(grid * grid))
        throw core::InputError("depth probe", "the depth source gave " + std::to_string(d.size()) +
                                                  " cells, not " + std::to_string(grid * grid));
      std::vector<float>& to = test ? test_depth : train_depth;
      to.insert(to.end(), d.begin(), d.end());
    }
  }
  if (train_batch.size == 0 || test_batch.size == 0)
    throw core::InputError("--data", "too few windows for the probes");

  struct Features {
    torch::Tensor h_now, h_next, commands, control, flow, tokens, pixels;
  };
  auto features = [&](const Batch& b) {
    torch::NoGradGuard no_grad;
    BatchTensors t = to_tensors(b);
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
      if (o.depth) tokens.push_back(z.view.reshape({-1, z.view.size(2)}));  // [b·grid², D]
    }
    const int64_t dh = now[0].size(2);
    f.h_now = torch::cat(now).reshape({-1, dh});  // [b·K, Dh], transition-major per window
    f.h_next = torch::cat(next).reshape({-1, dh});
    f.commands = t.actions.slice(1, 0, 2 * kK).reshape({-1, 2 * ModelConfig::kActionDims});
    f.control = torch::cat(control);
    f.flow = torch::cat(flow);
    if (o.depth) {  // only for the depth probe: they are large
      f.tokens = torch::cat(tokens);
      f.pixels = cell_pixels(t.view, meta.config.model.patch);
    }
    return f;
  };
  const Features tr = features(train_batch), te = features(test_batch);

  ProbeReport r;
  r.train_windows = train_batch.size;
  r.test_windows = test_batch.size;
  auto unrelated = [](const torch::Tensor& next) {
    return next.index({torch::randperm(next.size(0), torch::kLong)});
  };
  r.aligned = fit_mlp(torch::cat({tr.h_now, tr.h_next}, 1), tr.commands,
                      torch::cat({te.h_now, te.h_next}, 1), te.commands, o.mlp_steps);
  r.alone =
      fit_mlp(torch::cat({tr.h_now, torch::zeros_like(tr.h_next)}, 1), tr.commands,
              torch::cat({te.h_now, torch::zeros_like(te.h_next)}, 1), te.commands, o.mlp_steps);
  r.unrelated = fit_mlp(torch::cat({tr.h_now, unrelated(tr.h_next)}, 1), tr.commands,
                        torch::cat({te.h_now, unrelated(te.h_next)}, 1), te.commands, o.mlp_steps);
  // Last, so the probes above draw the same random numbers as before it existed.
  auto motion = [](std::vector<float>& v) {
    return torch::from_blob(v.data(), {int64_t(v.size()) / (2 * kVelocities), 2 * kVelocities})
        .clone();
  };
  r.ceiling =
      fit_mlp(motion(train_motion), tr.commands, motion(test_motion), te.commands, o.mlp_steps);
  r.flow = fit_mlp(tr.flow, tr.commands, te.flow, te.commands, o.mlp_steps);

  auto to_tensor = [](const std::vector<std::array<float, 3>>& v) {
    torch::Tensor t = torch::empty({int64_t(v.size()), 3});
    for (size_t i = 0; i < v.size(); ++i)
      for (int d = 0; d < 3; ++d) t[i][d] = v[i][d];
    return t;
  };
  const torch::Tensor y = to_tensor(train_disp), y_test = to_tensor(test_disp);
  const torch::Tensor predicted = ridge(tr.control, y, te.control, o.ridge);
  for (int d = 0; d < 3; ++d)
    r.displacement_axes[d] = score(predicted.select(1, d).unsqueeze(1),
                                   y_test.select(1, d).unsqueeze(1), y.select(1, d).unsqueeze(1));
  r.displacement = (r.displacement_axes[0] + r.displacement_axes[1] + r.displacement_axes[2]) / 3;

  if (o.depth) {
    auto column = [](std::vector<float>& v) {
      return torch::from_blob(v.data(), {int64_t(v.size()), 1}).clone();
    };
    const torch::Tensor d = column(train_depth), d_test = column(test_depth);
    r.has_depth = true;
    r.depth = score(ridge(tr.tokens, d, te.tokens, o.ridge), d_test, d);
    r.depth_pixels = score(ridge(tr.pixels, d, te.pixels, o.ridge), d_test, d);
  }
  return r;
}

}  // namespace skytopia::policy
