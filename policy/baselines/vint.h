// ViNT (Shah et al. 2023; paper, Baselines and Appendix "Baseline adaptation"): a transformer over
// context frames and the goal image that predicts waypoints and the temporal distance to the goal.
// As the paper adapts it, it also takes a metric goal (through the state) and flies goal-free (its
// goal token masked), and its waypoints become velocity commands through the demonstration
// controller (nav::track_waypoints).
//
// The encoder (ContextEncoder, which NoMaD shares, as NoMaD does ViNT's): one ResNet-18-style CNN
// embeds the `context` past views (one query, 7 steps, apart) and the current view as one token
// each; a second CNN takes the current view stacked with the goal view (ViNT's early fusion) as
// the goal token, masked out of every key unless m^g = 1; a state token carries [s̃, m^p, m^g].
// `layers` transformer blocks run over them and the output is the mean of the valid tokens.
//
// Heads: `waypoints` positions waypoint_spacing_s apart, in metres in the heading frame at t (L2),
// and the seconds to the goal view (L2, on image-goal examples only, weighted distance_weight).
// The distance head is trained as ViNT trains it; with no topological graph here, flight does not
// use it.
#pragma once

#include <deque>

#include "policy/baselines/bc.h"
#include "policy/model.h"

namespace skytopia::policy::baselines {

struct ContextEncoderImpl : torch::nn::Module {
  explicit ContextEncoderImpl(const Config& config);
  /// The pooled context [B, width]. `context` is [B, C, 3, S, S] (C = baseline.context), or
  /// undefined when C = 0.
  torch::Tensor forward(const BatchTensors& observation, const torch::Tensor& context);
  /// In flight (a batch of one): forward() with the views of the earlier queries as the context,
  /// the first view standing in before there are enough (as training repeats a flight's first
  /// frame). Each view's token is computed once and kept, so a query runs the CNN on its own
  /// view alone.
  torch::Tensor flight(const BatchTensors& observation);
  /// Forgets the views of the last episode.
  void forget() { history_.clear(); }
  /// FLOPs of flight(): one view through the CNN, then the transformer over every token.
  int64_t flops(int image_size, bool goal_view) const;
  /// View tokens [B, T, width] of views [B, T, 3, S, S].
  torch::Tensor tokens(const torch::Tensor& views);
  /// The pooled context from view tokens [B, C + 1, width], the current view's last.
  torch::Tensor pool(const BatchTensors& observation, const torch::Tensor& view_tokens);

  int frames;  ///< C
  int width;
  ResNet18 cnn{nullptr}, goal_cnn{nullptr};
  torch::nn::Linear view_in{nullptr}, goal_in{nullptr}, state_in{nullptr};
  torch::Tensor position;  ///< [1, C + 3, width]: context, current, goal, state
  torch::nn::ModuleList blocks;
  torch::nn::LayerNorm norm{nullptr};

 private:
  std::deque<torch::Tensor> history_;  ///< tokens [1, 1, width] of the last C queries' views
};
TORCH_MODULE(ContextEncoder);

class VintNetwork : public Network {
 public:
  explicit VintNetwork(const Config& config);
  std::vector<std::string> terms() const override { return {"waypoints", "distance"}; }
  std::vector<torch::Tensor> losses(const BatchTensors& batch, const TrainConfig& t) override;
  /// The tracked commands of each example's waypoints, normalised by `n`.
  torch::Tensor act(const BatchTensors& observation, const Normalizer& n, core::Rng* rng) override;
  void reset() override { encoder_->forget(); }
  /// The encoder and the waypoint head (the distance head is not used in flight).
  int64_t query_flops(int image_size, bool goal_view) const override;

  /// Waypoints [B, W, 2] (m) and distance [B] (s) from observations and their context.
  std::pair<torch::Tensor, torch::Tensor> forward(const BatchTensors& observation,
                                                  const torch::Tensor& context);

 private:
  torch::Tensor waypoints(const torch::Tensor& context);

  BaselineConfig config_;
  ContextEncoder encoder_{nullptr};
  torch::nn::Sequential waypoint_head_{nullptr}, distance_head_{nullptr};
};

/// The demonstration controller's chunk for each row of `waypoints` [B, W, 2] (metres, heading
/// frame, spacing_s apart), normalised by `n`: [B, 7, 3]. Shared by the waypoint methods.
torch::Tensor tracked_chunk(const torch::Tensor& waypoints, double spacing_s, const Normalizer& n);

/// Mean squared error of `predicted` [B] against the goal_time of the image-goal examples (m^g =
/// 1); zero when the batch has none. Shared by ViNT and NoMaD.
torch::Tensor distance_loss(const torch::Tensor& predicted, const BatchTensors& batch);

}  // namespace skytopia::policy::baselines
