// NoMaD (Sridhar et al. 2024; paper, Baselines and Appendix "Baseline adaptation"): ViNT's context
// encoder with goal masking, a diffusion head on the body-frame velocity chunk, and a
// temporal-distance head.
//
// Goal masking: the goal token is masked out of every key unless m^g = 1, and the training
// categorical (TrainConfig::goal_modes, the paper's by default) gives m^g = 1 with probability 0.4
// + 0.1 = 0.5, NoMaD's masking probability. The metric goal reaches it through the state token.
//
// Diffusion: DDPM with diffusion_steps steps (10, as NoMaD) and the squared-cosine schedule; a
// 1-D U-Net over the chunk (3 channels, 7 commands padded to 8) with two levels of unet_width and
// 2·unet_width channels, each residual block FiLM-conditioned on the context and the step. Loss:
// mean squared error of the predicted noise, plus distance_weight × the distance head's error
// (image-goal examples; flight does not use the distance). Terms: diffusion, distance.
#pragma once

#include "policy/baselines/vint.h"

namespace skytopia::policy::baselines {

/// A DDPM noise schedule (Ho et al. 2020) with squared-cosine ᾱ (Nichol & Dhariwal 2021), β capped
/// at 0.999; steps are 0..steps−1, step 0 the least noisy.
struct DdpmSchedule {
  explicit DdpmSchedule(int steps);
  /// x_k = √ᾱ_k·x_0 + √(1 − ᾱ_k)·ε, per row; `step` is [B] int64.
  torch::Tensor add_noise(const torch::Tensor& x0, const torch::Tensor& noise,
                          const torch::Tensor& step) const;
  /// One reverse step from x_k with predicted noise ε̂: the posterior mean from the clipped x̂_0,
  /// plus √β̃_k·z for k > 0 (the "fixed small" variance). At k = 0 it returns x̂_0.
  torch::Tensor reverse(const torch::Tensor& x, const torch::Tensor& predicted_noise, int step,
                        const torch::Tensor& z) const;

  int steps;
  std::vector<double> beta, alpha_bar;
};

/// A residual block of two 3-wide convolutions (GroupNorm, Mish) whose first output is scaled and
/// shifted by a linear map of the conditioning vector (FiLM).
struct FilmBlockImpl : torch::nn::Module {
  FilmBlockImpl(int in, int out, int condition);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& condition);
  /// FLOPs of forward() over `length` positions.
  int64_t flops(int64_t length) const;
  torch::nn::Conv1d conv1{nullptr}, conv2{nullptr}, skip{nullptr};
  torch::nn::GroupNorm norm1{nullptr}, norm2{nullptr};
  torch::nn::Linear film{nullptr};
};
TORCH_MODULE(FilmBlock);

/// Noise prediction ε̂(x_k, k, c): x [B, 7, 3], step [B] int64, context c [B, width] → [B, 7, 3].
struct Unet1dImpl : torch::nn::Module {
  Unet1dImpl(int width, int context, int diffusion_steps);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& step,
                        const torch::Tensor& context);
  /// FLOPs of one forward() on one example.
  int64_t flops() const;
  int diffusion_steps, width;
  torch::nn::Sequential step_mlp{nullptr};
  FilmBlock down0{nullptr}, down1{nullptr}, middle{nullptr}, up1{nullptr}, up0{nullptr};
  torch::nn::Conv1d downsample0{nullptr}, downsample1{nullptr}, out{nullptr};
  torch::nn::ConvTranspose1d upsample1{nullptr}, upsample0{nullptr};
};
TORCH_MODULE(Unet1d);

class NomadNetwork : public Network {
 public:
  explicit NomadNetwork(const Config& config);
  std::vector<std::string> terms() const override { return {"diffusion", "distance"}; }
  std::vector<torch::Tensor> losses(const BatchTensors& batch, const TrainConfig& t) override;
  /// diffusion_steps reverse steps from noise drawn from `rng`.
  torch::Tensor act(const BatchTensors& observation, const Normalizer& n, core::Rng* rng) override;
  bool samples() const override { return true; }
  void reset() override { encoder_->forget(); }
  /// The encoder and diffusion_steps U-Net passes (the distance head is not used in flight).
  int64_t query_flops(int image_size, bool goal_view) const override;

  /// The reverse chain from x_{K−1} = `noise` [B, 7, 3], with one z per step drawn from `rng`.
  torch::Tensor sample(const torch::Tensor& context, const torch::Tensor& noise, core::Rng* rng);

 private:
  BaselineConfig config_;
  DdpmSchedule schedule_;
  ContextEncoder encoder_{nullptr};
  Unet1d unet_{nullptr};
  torch::nn::Sequential distance_head_{nullptr};
};

}  // namespace skytopia::policy::baselines
