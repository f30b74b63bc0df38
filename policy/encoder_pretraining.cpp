#include "policy/encoder_pretraining.h"

#include <filesystem>
#include <thread>

#include "engine/core/error.h"
#include "policy/checkpoint.h"
#include "policy/objective.h"
#include "policy/optical_flow.h"
#include "policy/threads.h"
#include "policy/trainer.h"

namespace skytopia::policy {
namespace {

constexpr int kWarmup = 100;
constexpr int kStatBatches = 8;  // batches whose flow sets the targets' standardisation
constexpr double kSpreads = 4;   // where targets are clipped
constexpr int kCellTerms = 6;    // u, v, x·u, y·v, y·u, x·v

struct FlowTargets {
  torch::Tensor cells;   ///< [B·K, L, kCellTerms]
  torch::Tensor global;  ///< [B·K, kFlowFeatures]
};

// Between the first frames of h_k and h_{k+1}.
FlowTargets flow_targets(const torch::Tensor& clip, int grid) {
  const auto [from, to] = transition_frames(clip);
  const torch::Tensor c = cell_flow(from, to, grid);  // [B·K, L, 2]
  const torch::Tensor centre = (torch::arange(grid) + 0.5) * (2.0 / grid) - 1;
  const torch::Tensor x = centre.repeat({grid}).unsqueeze(0);           // [1, L], row-major
  const torch::Tensor y = centre.repeat_interleave(grid).unsqueeze(0);  // [1, L]
  const torch::Tensor u = c.select(2, 0), v = c.select(2, 1);
  return {torch::stack({u, v, x * u, y * v, y * u, x * v}, 2), global_flow(from, to)};
}

struct Standardiser {
  torch::Tensor mean, spread;
  explicit Standardiser(const torch::Tensor& seen)  // [..., D]: over every dim but the last
      : mean(seen.reshape({-1, seen.size(-1)}).mean(0)),
        spread(seen.reshape({-1, seen.size(-1)}).std(0) + 1e-6) {}
  torch::Tensor operator()(const torch::Tensor& t) const {
    return ((t - mean) / spread).clamp(-kSpreads, kSpreads);
  }
};

}  // namespace

EncoderPretrainSummary pretrain_encoder(const ModelConfig& m, const DemoDataset& data,
                                        const EncoderPretrainOptions& o,
                                        const std::function<void(int, int, double)>& on_step) {
  if (data.image_size() != m.image_size)
    throw core::InputError("encoder pretraining", "data and model image sizes differ");
  set_threads(o.threads > 0 ? o.threads : int(std::thread::hardware_concurrency()));
  torch::manual_seed(o.seed);
  const int grid = m.image_size / m.encoder_patch;
  VideoEncoder encoder(m);
  torch::nn::Linear cell_head(2 * m.encoder_width, kCellTerms);
  torch::nn::Sequential global_head(torch::nn::Linear(2 * m.encoder_width, m.inverse_hidden),
                                    torch::nn::GELU(),
                                    torch::nn::Linear(m.inverse_hidden, kFlowFeatures));
  std::vector<torch::Tensor> params = encoder->parameters();
  for (const torch::Tensor& p : cell_head->parameters()) params.push_back(p);
  for (const torch::Tensor& p : global_head->parameters()) params.push_back(p);
  torch::optim::AdamW adam(params, torch::optim::AdamWOptions(o.lr).weight_decay(1e-4));
  TrainConfig sampling;  // only clips are used: goal modes and jitter do not matter
  sampling.jitter = 0;
  const Normalizer norm;
  auto clips = [&](uint64_t stream) {
    core::Rng rng = core::Rng(o.seed).fork(stream);
    return to_tensors(data.sample(o.batch, sampling, norm, &rng)).clip;
  };

  // Standardisation from a few batches drawn apart from training's.
  std::vector<torch::Tensor> seen_cells, seen_global;
  for (int i = 0; i < kStatBatches; ++i) {
    const FlowTargets t = flow_targets(clips(1'000'000 + i), grid);
    seen_cells.push_back(t.cells);
    seen_global.push_back(t.global);
  }
  const Standardiser cells(torch::cat(seen_cells)), global(torch::cat(seen_global));

  EncoderPretrainSummary s;
  std::vector<double> losses;
  for (int step = 0; step < o.steps; ++step) {
    for (auto& group : adam.param_groups())
      group.options().set_lr(scheduled_lr(o.lr, o.lr / 100, kWarmup, o.steps, step));
    const torch::Tensor clip = clips(static_cast<uint64_t>(step));
    const int64_t b = clip.size(0);
    const FlowTargets raw = flow_targets(clip, grid);
    const torch::Tensor cell_target = cells(raw.cells), global_target = global(raw.global);
    const torch::Tensor h = encoder(clip);  // [B, 4, L, Dh]
    const torch::Tensor tokens = torch::cat({h.slice(1, 0, kK), h.slice(1, 1, kK + 1)}, 3)
                                     .reshape({b * kK, h.size(2), -1});  // [B·K, L, 2·Dh]
    const torch::Tensor pooled = tokens.mean(1);
    const torch::Tensor loss = torch::smooth_l1_loss(cell_head(tokens), cell_target) +
                               torch::smooth_l1_loss(global_head->forward(pooled), global_target);
    adam.zero_grad();
    loss.backward();
    torch::nn::utils::clip_grad_norm_(params, 1.0);
    adam.step();
    losses.push_back(loss.item<double>());
    if (step < 20)
      s.mean_loss += (torch::smooth_l1_loss(torch::zeros_like(cell_target), cell_target) +
                      torch::smooth_l1_loss(torch::zeros_like(global_target), global_target))
                         .item<double>();
    if (on_step) on_step(step + 1, o.steps, losses.back());
  }
  auto average = [&](size_t from, size_t to) {
    double sum = 0;
    for (size_t i = from; i < to; ++i) sum += losses[i];
    return to > from ? sum / (to - from) : 0;
  };
  s.steps = o.steps;
  s.first_loss = average(0, std::min<size_t>(20, losses.size()));
  s.last_loss = average(losses.size() - std::min<size_t>(20, losses.size()), losses.size());
  s.mean_loss /= std::max(1, std::min(20, o.steps));
  save_encoder(o.out, encoder, m);
  return s;
}

}  // namespace skytopia::policy
