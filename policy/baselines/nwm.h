// NWM-lite (after Bar et al. 2025's Navigation World Models; paper, Baselines and Appendix
// "Baseline adaptation"): a latent world model that plans. It keeps NWM's structure, an
// autoencoder's latent and a next-latent predictor conditioned on actions, at a size this machine
// trains, and plans with the cross-entropy method (CEM) over action sequences.
//
// Model: a ResNet-18-style encoder gives a latent of `width` features (layer-normalised, so its
// scale cannot collapse); a convolutional decoder reconstructs the view from it (training only, in
// place of NWM's VAE decoder); the predictor maps (latent, 7-command chunk) to the latent after the
// chunk, as a residual MLP. Loss: reconstruction MSE + MSE of the predicted latent against the
// encoder's latent of o_{t+7} (stop-gradient). Terms: recon, predict.
//
// Planning (each query, a batch of one): CEM over plan_chunks chunks of constant commands, in
// normalised units: cem_iterations rounds of cem_population candidates drawn from a Gaussian refit
// to the cem_elites best. A candidate's score is the cosine similarity of its final predicted
// latent to the goal's latent (NWM ranks decoded frames with LPIPS; the lite version ranks
// latents). The goal latent, as the paper adapts NWM:
//   image goal   the goal view's latent;
//   point goal   an imagined goal view: the latent predicted along the straight path to the metric
//                goal, flown by the demonstration controller (nav::track_waypoints);
//   goal-free    a black goal image's latent.
// The plan's first chunk is flown, then it plans again. It is slow by design: bench policy gives
// its cost.
#pragma once

#include "policy/baselines/bc.h"

namespace skytopia::policy::baselines {

class NwmNetwork : public Network {
 public:
  explicit NwmNetwork(const Config& config);
  std::vector<std::string> terms() const override { return {"recon", "predict"}; }
  std::vector<torch::Tensor> losses(const BatchTensors& batch, const TrainConfig& t) override;
  torch::Tensor act(const BatchTensors& observation, const Normalizer& n, core::Rng* rng) override;
  /// CEM draws its populations from `rng`.
  bool samples() const override { return true; }
  int64_t query_flops(int image_size, bool goal_view) const override;

  /// Latents [B, width] of views [B, 3, S, S].
  torch::Tensor encode(const torch::Tensor& view);
  /// Views [B, 3, S, S] in [0, 1] from latents.
  torch::Tensor decode(const torch::Tensor& latent);
  /// The latent after each row's chunk [B, 7, 3].
  torch::Tensor predict(const torch::Tensor& latent, const torch::Tensor& chunk);
  /// The latent after flying `chunks` [H, 7, 3] in turn from `latent` [1, width].
  torch::Tensor roll_out(torch::Tensor latent, const torch::Tensor& chunks);
  /// CEM from `latent` [1, width] towards `goal` [1, width]: the best mean found, [H, 3], one
  /// constant command per chunk, normalised.
  torch::Tensor plan(const torch::Tensor& latent, const torch::Tensor& goal, core::Rng* rng);

 private:
  BaselineConfig config_;
  int image_size_;
  ResNet18 cnn_{nullptr};
  torch::nn::Linear to_latent_{nullptr}, from_latent_{nullptr};
  torch::nn::Sequential decoder_{nullptr}, predictor_{nullptr};
};

}  // namespace skytopia::policy::baselines
