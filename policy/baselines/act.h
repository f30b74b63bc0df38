// ACT (Zhao et al. 2023; paper, Baselines): action chunking with a conditional VAE and a
// transformer encoder–decoder, with the chunk of 7 that every policy here uses.
//
// Training: a CVAE encoder (a transformer over a class token, the state and the 7 commands) gives
// q(z | chunk, state); the policy encodes the view's ResNet-18 feature map (and, where m^g = 1, the
// goal view's) as tokens with the state, the mode flags and z, and a decoder's 7 learned queries
// read out the chunk. Loss: L1 on the chunk + kl_weight · KL(q ‖ N(0, I)); terms act and kl.
//
// Inference: z = 0 (the prior's mean) and temporal ensembling: the policy is queried every
// ensemble_stride commands, and each command executed is the weighted mean of every chunk that
// predicted it, weight exp(−m·i) for the i-th oldest (ACT's scheme).
#pragma once

#include <deque>

#include "policy/baselines/bc.h"
#include "policy/model.h"

namespace skytopia::policy::baselines {

/// A pre-norm decoder block: self-attention over the queries, cross-attention to `memory` (keys
/// masked by `memory_mask` [B, 1, 1, T], true where valid), then an MLP.
struct DecoderBlockImpl : torch::nn::Module {
  DecoderBlockImpl(int width, int heads);
  torch::Tensor forward(torch::Tensor x, const torch::Tensor& memory,
                        const torch::Tensor& memory_mask);
  int heads;
  Block self{nullptr};
  torch::nn::LayerNorm norm_q{nullptr}, norm_m{nullptr};
  torch::nn::Linear q{nullptr}, kv{nullptr}, out{nullptr};
};
TORCH_MODULE(DecoderBlock);

class ActNetwork : public Network {
 public:
  explicit ActNetwork(const Config& config);
  std::vector<std::string> terms() const override { return {"act", "kl"}; }
  std::vector<torch::Tensor> losses(const BatchTensors& batch, const TrainConfig& t) override;
  torch::Tensor act(const BatchTensors& observation, const Normalizer& n, core::Rng* rng) override;
  void reset() override { history_.clear(); }
  int commands_per_query() const override { return config_.ensemble_stride; }
  /// The policy's pass alone: the CVAE encoder runs only in training.
  int64_t query_flops(int image_size, bool goal_view) const override;

  /// The chunk [B, 7, 3] decoded from observations and latents z [B, latent].
  torch::Tensor decode(const BatchTensors& observation, const torch::Tensor& z);
  /// q(z | chunk, state): mean and log-variance, each [B, latent].
  std::pair<torch::Tensor, torch::Tensor> posterior(const torch::Tensor& actions,
                                                    const torch::Tensor& state);

 private:
  BaselineConfig config_;
  ResNet18 cnn_{nullptr};
  torch::nn::Conv2d project_{nullptr};  ///< feature map channels → width
  torch::Tensor view_position_, goal_position_, queries_, query_position_;
  torch::nn::Linear state_in_{nullptr}, latent_in_{nullptr}, action_out_{nullptr};
  torch::nn::LayerNorm final_norm_{nullptr};
  torch::nn::ModuleList encoder_, decoder_;
  // The CVAE encoder (training only).
  torch::Tensor cls_, posterior_position_;
  torch::nn::Linear posterior_state_{nullptr}, posterior_action_{nullptr}, posterior_out_{nullptr};
  torch::nn::ModuleList posterior_blocks_;
  /// Chunks of this episode that still predict a coming command, oldest first, each with how
  /// many of its commands have run.
  std::deque<std::pair<torch::Tensor, int>> history_;
};

}  // namespace skytopia::policy::baselines
