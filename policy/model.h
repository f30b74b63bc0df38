// The Skytopia policy's modules in libtorch (paper, Method and Appendix "Architecture"), at a size
// that trains on 2 CPU cores. Shapes in comments: B batch, S image side, D backbone width, Dh
// latent width, W action-head width, L latent tokens per state, N = 7, K = 3.
//
//   policy::SkytopiaModel m(config.model);
//   policy::BackboneOutput z = m->backbone(view, goal_view, state, modes, m->prediction_queries);
//   torch::Tensor h = m->encoder(clip);                        // [B, 4, L, Dh], frozen
//   torch::Tensor h_next = m->forward_head(h, z.prediction);   // [B, 3, L, Dh]
//   torch::Tensor v = m->head(noisy_chunk, tau, z.control, state, modes);   // [B, 7, 3]
//
// Only train.cpp, deployed.cpp, bench and the tests include this header: torch headers are slow to
// compile, so everything else talks to the policy through torch-free headers.
#pragma once

#include <torch/torch.h>

#include "policy/config.h"

namespace skytopia::policy {

/// Pre-norm transformer block. `mask` is [T, T] or [B, 1, T, T], true where a query may attend.
struct BlockImpl : torch::nn::Module {
  BlockImpl(int width, int heads);
  torch::Tensor forward(torch::Tensor x, const torch::Tensor& mask = {});
  int heads;
  torch::nn::LayerNorm norm1{nullptr}, norm2{nullptr};
  torch::nn::Linear qkv{nullptr}, out{nullptr}, fc1{nullptr}, fc2{nullptr};
};
TORCH_MODULE(Block);

/// Multi-head attention of q [B, Tq, W] over k, v [B, Tk, W]; mask as in Block.
torch::Tensor attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                        int heads, const torch::Tensor& mask);

struct BackboneOutput {
  torch::Tensor control;     ///< z^c [B, 32, D]
  torch::Tensor view;        ///< the current view's tokens after the last block [B, S²/P², D]
  torch::Tensor prediction;  ///< z^p [B, K·8, D]; undefined when no prediction queries were given
};

/// B_θ. Tokens: current view, goal view (S²/P² spatial tokens, or one pooled token with
/// pooled_goal; with stacked_goal patchified from the goal view stacked on the current view), the
/// state token [s̃, m^p, m^g], then z^c, then z^p. View and state tokens see each other; z^c sees
/// them and itself, z^p them and itself. Because neither query group sees the other, dropping z^p
/// (deployment) leaves z^c exactly as it was. A missing goal view (m^g = 0) is masked out of every
/// key, which is the same as leaving its tokens out.
struct BackboneImpl : torch::nn::Module {
  explicit BackboneImpl(const ModelConfig& c);
  /// view, goal_view [B, 3, S, S]; state [B, 13]; modes [B, 2]; prediction_queries [1, K·8, D]
  /// or undefined. goal_view may be undefined when no example has m^g = 1.
  BackboneOutput forward(const torch::Tensor& view, const torch::Tensor& goal_view,
                         const torch::Tensor& state, const torch::Tensor& modes,
                         const torch::Tensor& prediction_queries = {});
  ModelConfig config;
  torch::nn::Conv2d patchify{nullptr};
  torch::nn::Sequential stem{nullptr};       ///< with conv_stem, in place of patchify
  torch::nn::Conv2d goal_patchify{nullptr};  ///< with stacked_goal only: [o^g, o_t] → goal tokens
  torch::Tensor view_position, goal_position, view_type, goal_type, control_queries;
  torch::nn::Linear state_in{nullptr};
  torch::nn::ModuleList blocks;
  torch::nn::LayerNorm norm{nullptr};
};
TORCH_MODULE(Backbone);

/// f_φ: tubelet-2 patches of an 8-frame clip and a transformer over all of them.
struct VideoEncoderImpl : torch::nn::Module {
  explicit VideoEncoderImpl(const ModelConfig& c);
  /// clip [B, 8, 3, S, S] → h [B, 4, L, Dh].
  torch::Tensor forward(const torch::Tensor& clip);
  ModelConfig config;
  torch::nn::Conv3d tubelets{nullptr};
  torch::Tensor position;
  torch::nn::ModuleList blocks;
  torch::nn::LayerNorm norm{nullptr};
};
TORCH_MODULE(VideoEncoder);

/// P_ψ. Window k holds h_k's L tokens and z^p_k's 8; attention is free within a window and causal
/// across windows, and the outputs at h_k's tokens predict h_{k+1}.
struct ForwardHeadImpl : torch::nn::Module {
  explicit ForwardHeadImpl(const ModelConfig& c);
  /// h [B, K, L, Dh] (h_0..h_{K−1}), z^p [B, K·8, D] → ĥ [B, K, L, Dh] (ĥ_1..ĥ_K).
  torch::Tensor forward(const torch::Tensor& h, const torch::Tensor& prediction);
  /// [T, T] window-causal mask for K windows of `tokens_per_window`.
  static torch::Tensor window_mask(int windows, int tokens_per_window);
  ModelConfig config;
  torch::nn::Linear latent_in{nullptr}, token_in{nullptr}, latent_out{nullptr};
  torch::Tensor position;
  torch::nn::ModuleList blocks;
  torch::nn::LayerNorm norm{nullptr};
};
TORCH_MODULE(ForwardHead);

/// Q_ξ: a 2-layer MLP on spatially pooled (h_k, ĥ_{k+1}), shared over k, giving the 2 commands of
/// transition k.
struct InverseHeadImpl : torch::nn::Module {
  explicit InverseHeadImpl(const ModelConfig& c);
  /// h, h_next [B, K, L, Dh] → [B, 2K, 3].
  torch::Tensor forward(const torch::Tensor& h, const torch::Tensor& h_next);
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};
};
TORCH_MODULE(InverseHead);

/// G_χ (not in the paper; trained only when TrainConfig::lambda_goal > 0): a 2-layer MLP on
/// mean-pooled z^c that says where the goal view was taken, as DemoDataset's goal_pose. It teaches
/// z^c to locate the goal view, which the action head reads; deployment drops it like P_ψ and Q_ξ.
struct GoalPoseHeadImpl : torch::nn::Module {
  explicit GoalPoseHeadImpl(const ModelConfig& c);
  /// z^c [B, 32, D] → [B, 3]: x and y in units of kMetresPerUnit, the yaw turned in π rad.
  torch::Tensor forward(const torch::Tensor& control);
  /// What one unit of each output is: 4 m for x and y (about what the expert flies in the longest
  /// Δ, 4 s), π rad for the yaw.
  static constexpr float kMetresPerUnit = 4.f;
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};
};
TORCH_MODULE(GoalPoseHead);

/// D_δ (not in the paper; trained only when TrainConfig::lambda_depth > 0): a linear map from each
/// of the current view's tokens after the backbone to its patch's P² depths, squashed to [0, 1]
/// like DemoDataset's depth target. Deployment drops it.
struct DepthHeadImpl : torch::nn::Module {
  explicit DepthHeadImpl(const ModelConfig& c);
  /// view tokens [B, (S/P)², D] → [B, S, S]
  torch::Tensor forward(const torch::Tensor& view_tokens);
  int grid, patch;
  torch::nn::Linear out{nullptr};
};
TORCH_MODULE(DepthHead);

/// v_ω: a DiT over the chunk's N tokens with adaLN-Zero conditioning on (τ, s̃), cross-attending to
/// z^c. With HeadKind::kRegression the same network is called with x = 0, τ = 0 and predicts A.
struct ActionHeadImpl : torch::nn::Module {
  explicit ActionHeadImpl(const ModelConfig& c);
  /// x [B·m, 7, 3], tau [B·m], z^c [B, 32, D], state [B, 13], modes [B, 2] → [B·m, 7, 3]: m noise
  /// samples per condition, each condition's samples adjacent.
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& tau,
                        const torch::Tensor& control, const torch::Tensor& state,
                        const torch::Tensor& modes);
  /// The condition beside τ: [state, modes], or s_t alone (goal dims and modes zeroed) when
  /// !config.head_goal.
  torch::Tensor condition(const torch::Tensor& state, const torch::Tensor& modes) const;
  ModelConfig config;
  torch::nn::Linear action_in{nullptr}, context_in{nullptr}, action_out{nullptr};
  torch::nn::Sequential time_mlp{nullptr}, state_mlp{nullptr};
  torch::Tensor position;
  struct Layer {
    torch::nn::LayerNorm norm1{nullptr}, norm2{nullptr}, norm3{nullptr};
    torch::nn::Linear qkv{nullptr}, self_out{nullptr}, q{nullptr}, kv{nullptr}, cross_out{nullptr};
    torch::nn::Linear fc1{nullptr}, fc2{nullptr}, modulation{nullptr};
  };
  std::vector<Layer> layers;
  torch::nn::LayerNorm final_norm{nullptr};
  torch::nn::Linear final_modulation{nullptr};
};
TORCH_MODULE(ActionHead);

/// Everything that trains. Deployment keeps `backbone` (without prediction_queries) and `head`.
struct SkytopiaModelImpl : torch::nn::Module {
  explicit SkytopiaModelImpl(const ModelConfig& c);
  ModelConfig config;
  Backbone backbone{nullptr};
  torch::Tensor prediction_queries;  ///< ⟨q^p⟩ [1, K·8, D]
  VideoEncoder encoder{nullptr};     ///< frozen: no gradients, never in the optimizer
  ForwardHead forward_head{nullptr};
  InverseHead inverse_head{nullptr};
  ActionHead head{nullptr};
  /// G_χ, registered last, so that the other modules' initial weights are drawn as before it.
  GoalPoseHead goal_head{nullptr};
  DepthHead depth_head{nullptr};  ///< D_δ, registered after G_χ for the same reason
};
TORCH_MODULE(SkytopiaModel);

/// Sinusoidal features of τ·1000 (the paper's 1000 buckets), [B] → [B, width].
torch::Tensor time_features(const torch::Tensor& tau, int width);

}  // namespace skytopia::policy
