#include "policy/encoder_pretraining.h"

#include <filesystem>
#include <thread>

#include "engine/core/error.h"
#include "policy/checkpoint.h"
#include "policy/objective.h"

namespace skytopia::policy {
namespace {

// Predicts o_{2k+2} − o_{2k} patch by patch from o_{2k}'s patches and the pooled (h̄_k, h̄_{k+1}).
struct MotionDecoderImpl : torch::nn::Module {
  explicit MotionDecoderImpl(const ModelConfig& c) : patch(c.encoder_patch) {
    const int d = c.encoder_width;
    frame_in = register_module(
        "frame_in", torch::nn::Conv2d(torch::nn::Conv2dOptions(3, d, patch).stride(patch)));
    motion_in = register_module("motion_in", torch::nn::Linear(2 * c.encoder_width, d));
    block = register_module("block", Block(d, c.heads));
    out = register_module("out", torch::nn::Linear(d, 3 * patch * patch));
    // Starts at "no motion", the copy baseline, so any learning shows as a loss below it.
    torch::nn::init::zeros_(out->weight);
    torch::nn::init::zeros_(out->bias);
  }
  /// frame [N, 3, S, S], pooled pair [N, 2·Dh] → [N, L, 3·P²].
  torch::Tensor forward(const torch::Tensor& frame, const torch::Tensor& pair) {
    torch::Tensor x = frame_in(frame).flatten(2).transpose(1, 2);  // [N, L, D]
    x = x + motion_in(pair).unsqueeze(1);
    return out(block(x));
  }
  int patch;
  torch::nn::Conv2d frame_in{nullptr};
  torch::nn::Linear motion_in{nullptr}, out{nullptr};
  Block block{nullptr};
};
TORCH_MODULE(MotionDecoder);

// [N, 3, S, S] → [N, L, 3·P²], patches in the order the convolutions flatten them.
torch::Tensor patches(const torch::Tensor& frames, int p) {
  const int64_t n = frames.size(0), s = frames.size(2), g = s / p;
  return frames.view({n, 3, g, p, g, p}).permute({0, 2, 4, 1, 3, 5}).reshape({n, g * g, 3 * p * p});
}

}  // namespace

EncoderPretrainSummary pretrain_encoder(const ModelConfig& m, const DemoDataset& data,
                                        const EncoderPretrainOptions& o,
                                        const std::function<void(int, int, double)>& on_step) {
  if (data.image_size() != m.image_size)
    throw core::InputError("encoder pretraining", "data and model image sizes differ");
  torch::set_num_threads(o.threads > 0 ? o.threads
                                       : int(std::max(1u, std::thread::hardware_concurrency())));
  torch::manual_seed(o.seed);
  VideoEncoder encoder(m);
  MotionDecoder decoder(m);
  std::vector<torch::Tensor> params = encoder->parameters();
  for (const torch::Tensor& p : decoder->parameters()) params.push_back(p);
  torch::optim::AdamW adam(params, torch::optim::AdamWOptions(o.lr).weight_decay(1e-4));
  TrainConfig sampling;  // only clips are used: goal modes and jitter do not matter
  sampling.jitter = 0;
  const Normalizer norm;

  EncoderPretrainSummary s;
  std::vector<double> losses;
  for (int step = 0; step < o.steps; ++step) {
    core::Rng rng = core::Rng(o.seed).fork(static_cast<uint64_t>(step));
    const torch::Tensor clip = to_tensors(data.sample(o.batch, sampling, norm, &rng)).clip;
    const int64_t b = clip.size(0);
    const torch::Tensor pooled = encoder(clip).mean(2);  // [B, 4, Dh]
    const torch::Tensor pair =
        torch::cat({pooled.slice(1, 0, kK), pooled.slice(1, 1, kK + 1)}, 2).reshape({b * kK, -1});
    // Frames 0, 2, 4 and the frames two later, 2, 4, 6: [B·K, 3, S, S].
    const torch::Tensor from = clip.slice(1, 0, 2 * kK, 2).reshape({b * kK, 3, m.image_size, -1});
    const torch::Tensor to = clip.slice(1, 2, 2 * kK + 2, 2).reshape({b * kK, 3, m.image_size, -1});
    const torch::Tensor target = patches(to - from, m.encoder_patch);
    const torch::Tensor loss = (decoder(from, pair) - target).pow(2).mean();
    adam.zero_grad();
    loss.backward();
    torch::nn::utils::clip_grad_norm_(params, 1.0);
    adam.step();
    losses.push_back(loss.item<double>());
    if (step < 20) s.copy_loss += target.pow(2).mean().item<double>();
    if (on_step) on_step(step + 1, o.steps, losses.back());
  }
  auto mean = [&](size_t from, size_t to) {
    double sum = 0;
    for (size_t i = from; i < to; ++i) sum += losses[i];
    return to > from ? sum / (to - from) : 0;
  };
  s.steps = o.steps;
  s.first_loss = mean(0, std::min<size_t>(20, losses.size()));
  s.last_loss = mean(losses.size() - std::min<size_t>(20, losses.size()), losses.size());
  s.copy_loss /= std::min(20, o.steps);
  save_encoder(o.out, encoder, m);
  return s;
}

}  // namespace skytopia::policy
