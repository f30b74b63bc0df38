#include "policy/baselines/nomad.h"

#include <cmath>

#include "engine/core/error.h"
#include "policy/flops.h"

namespace skytopia::policy::baselines {
namespace {

namespace nn = torch::nn;

constexpr double kPi = 3.14159265358979323846;
constexpr int kStepFeatures = 32;

// ᾱ(t) of the squared-cosine schedule, t in [0, 1].
double cosine_alpha_bar(double t) {
  const double c = std::cos((t + 0.008) / 1.008 * kPi / 2);
  return c * c;
}

torch::Tensor per_row(const std::vector<double>& values, const torch::Tensor& step) {
  return torch::tensor(values, torch::kDouble)
      .index_select(0, step)
      .to(torch::kFloat)
      .view({-1, 1, 1});
}

}  // namespace

DdpmSchedule::DdpmSchedule(int steps_) : steps(steps_) {
  SKY_DEMAND(steps > 0);
  double product = 1;
  for (int i = 0; i < steps; ++i) {
    const double b = std::min(
        1 - cosine_alpha_bar((i + 1.0) / steps) / cosine_alpha_bar(static_cast<double>(i) / steps),
        0.999);
    product *= 1 - b;
    beta.push_back(b);
    alpha_bar.push_back(product);
  }
}

torch::Tensor DdpmSchedule::add_noise(const torch::Tensor& x0, const torch::Tensor& noise,
                                      const torch::Tensor& step) const {
  const torch::Tensor ab = per_row(alpha_bar, step);
  return ab.sqrt() * x0 + (1 - ab).sqrt() * noise;
}

torch::Tensor DdpmSchedule::reverse(const torch::Tensor& x, const torch::Tensor& predicted_noise,
                                    int k, const torch::Tensor& z) const {
  SKY_DEMAND(k >= 0 && k < steps);
  const double ab = alpha_bar[k], ab_prev = k > 0 ? alpha_bar[k - 1] : 1.0, b = beta[k];
  const torch::Tensor x0 = ((x - std::sqrt(1 - ab) * predicted_noise) / std::sqrt(ab)).clamp(-1, 1);
  if (k == 0) return x0;  // the posterior mean at k = 0 is x̂_0 itself
  const torch::Tensor mean =
      std::sqrt(ab_prev) * b / (1 - ab) * x0 + std::sqrt(1 - b) * (1 - ab_prev) / (1 - ab) * x;
  const double variance = std::max((1 - ab_prev) / (1 - ab) * b, 1e-20);
  return mean + std::sqrt(variance) * z;
}

FilmBlockImpl::FilmBlockImpl(int in, int out, int condition) {
  conv1 = register_module("conv1", nn::Conv1d(nn::Conv1dOptions(in, out, 3).padding(1)));
  conv2 = register_module("conv2", nn::Conv1d(nn::Conv1dOptions(out, out, 3).padding(1)));
  norm1 = register_module("norm1", nn::GroupNorm(nn::GroupNormOptions(8, out)));
  norm2 = register_module("norm2", nn::GroupNorm(nn::GroupNormOptions(8, out)));
  film = register_module("film", nn::Linear(condition, 2 * out));
  if (in != out) skip = register_module("skip", nn::Conv1d(nn::Conv1dOptions(in, out, 1)));
}

torch::Tensor FilmBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& condition) {
  torch::Tensor h = torch::mish(norm1(conv1(x)));
  const std::vector<torch::Tensor> scale_shift = film(condition).unsqueeze(-1).chunk(2, 1);
  h = h * (1 + scale_shift[0]) + scale_shift[1];
  h = torch::mish(norm2(conv2(h)));
  return h + (skip ? skip(x) : x);
}

int64_t FilmBlockImpl::flops(int64_t length) const {
  const int64_t in = conv1->options.in_channels(), out = conv1->options.out_channels();
  return conv_flops(length, in, out, 3) + conv_flops(length, out, out, 3) +
         linear_flops(1, film->options.in_features(), 2 * out) +
         (skip ? conv_flops(length, in, out, 1) : 0);
}

Unet1dImpl::Unet1dImpl(int w, int context, int diffusion_steps_)
    : diffusion_steps(diffusion_steps_), width(w) {
  step_mlp = register_module(
      "step_mlp", nn::Sequential(nn::Linear(kStepFeatures, 2 * kStepFeatures), nn::Mish(),
                                 nn::Linear(2 * kStepFeatures, kStepFeatures)));
  const int c = context + kStepFeatures;
  down0 = register_module("down0", FilmBlock(kA, w, c));
  down1 = register_module("down1", FilmBlock(w, 2 * w, c));
  middle = register_module("middle", FilmBlock(2 * w, 2 * w, c));
  up1 = register_module("up1", FilmBlock(4 * w, 2 * w, c));
  up0 = register_module("up0", FilmBlock(3 * w, w, c));
  auto down = [](int ch) { return nn::Conv1d(nn::Conv1dOptions(ch, ch, 3).stride(2).padding(1)); };
  auto up = [](int ch) {
    return nn::ConvTranspose1d(nn::ConvTranspose1dOptions(ch, ch, 4).stride(2).padding(1));
  };
  downsample0 = register_module("downsample0", down(w));
  downsample1 = register_module("downsample1", down(2 * w));
  upsample1 = register_module("upsample1", up(2 * w));
  upsample0 = register_module("upsample0", up(2 * w));
  out = register_module("out", nn::Conv1d(nn::Conv1dOptions(w, kA, 1)));
}

int64_t Unet1dImpl::flops() const {
  const int64_t w = width;
  return linear_flops(1, kStepFeatures, 2 * kStepFeatures) +
         linear_flops(1, 2 * kStepFeatures, kStepFeatures) + down0->flops(8) +
         conv_flops(4, w, w, 3) + down1->flops(4) + conv_flops(2, 2 * w, 2 * w, 3) +
         middle->flops(2) + conv_flops(2, 2 * w, 2 * w, 4) + up1->flops(4) +
         conv_flops(4, 2 * w, 2 * w, 4) + up0->flops(8) + conv_flops(8, w, kA, 1);
}

torch::Tensor Unet1dImpl::forward(const torch::Tensor& x, const torch::Tensor& step,
                                  const torch::Tensor& context) {
  const torch::Tensor features = time_features(step.to(torch::kFloat) / 1000, kStepFeatures);
  const torch::Tensor c = torch::cat({context, step_mlp->forward(features)}, 1);
  torch::Tensor h = x.transpose(1, 2);                 // [B, 3, 7]
  h = torch::cat({h, h.slice(2, kN - 1, kN)}, 2);      // [B, 3, 8]: the last command repeated
  const torch::Tensor e0 = down0(h, c);                // [B, w, 8]
  const torch::Tensor e1 = down1(downsample0(e0), c);  // [B, 2w, 4]
  torch::Tensor m = middle(downsample1(e1), c);        // [B, 2w, 2]
  m = up1(torch::cat({upsample1(m), e1}, 1), c);       // [B, 2w, 4]
  m = up0(torch::cat({upsample0(m), e0}, 1), c);       // [B, w, 8]
  return out(m).slice(2, 0, kN).transpose(1, 2);       // [B, 7, 3]
}

NomadNetwork::NomadNetwork(const Config& config)
    : config_(config.baseline), schedule_(config.baseline.diffusion_steps) {
  encoder_ = register_module("encoder", ContextEncoder(config));
  unet_ =
      register_module("unet", Unet1d(config_.unet_width, config_.width, config_.diffusion_steps));
  distance_head_ = register_module(
      "distance_head", nn::Sequential(nn::Linear(config_.width, config_.mlp_hidden), nn::ReLU(),
                                      nn::Linear(config_.mlp_hidden, 1)));
}

int64_t NomadNetwork::query_flops(int image_size, bool goal_view) const {
  return encoder_->flops(image_size, goal_view) + schedule_.steps * unet_->flops();
}

std::vector<torch::Tensor> NomadNetwork::losses(const BatchTensors& batch, const TrainConfig&) {
  const torch::Tensor c = encoder_(batch, batch.context);
  const int64_t n = batch.actions.size(0);
  const torch::Tensor noise = torch::randn_like(batch.actions);
  const torch::Tensor step = torch::randint(0, schedule_.steps, {n}, torch::kLong);
  const torch::Tensor predicted = unet_(schedule_.add_noise(batch.actions, noise, step), step, c);
  const torch::Tensor diffusion = (predicted - noise).pow(2).mean();
  const torch::Tensor distance = distance_loss(distance_head_->forward(c).squeeze(1), batch);
  return {diffusion + config_.distance_weight * distance, diffusion, distance};
}

torch::Tensor NomadNetwork::sample(const torch::Tensor& context, const torch::Tensor& noise,
                                   core::Rng* rng) {
  const int64_t n = noise.size(0);
  torch::Tensor x = noise;
  for (int k = schedule_.steps - 1; k >= 0; --k) {
    const torch::Tensor eps = unet_(x, torch::full({n}, k, torch::kLong), context);
    x = schedule_.reverse(x, eps, k, k > 0 ? normal_noise({n, kN, kA}, rng) : torch::Tensor());
  }
  return x;
}

torch::Tensor NomadNetwork::act(const BatchTensors& o, const Normalizer&, core::Rng* rng) {
  SKY_DEMAND(rng != nullptr);
  const torch::Tensor c = o.context.defined() ? encoder_(o, o.context) : encoder_->flight(o);
  return sample(c, normal_noise({o.view.size(0), kN, kA}, rng), rng);
}

}  // namespace skytopia::policy::baselines
