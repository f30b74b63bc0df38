// NavMorph-lite (after Yao et al. 2025; paper, Baselines and Appendix "Baseline adaptation"): a
// recurrent state-space model (RSSM) with a contextual evolution memory, conditioned on the goal,
// with an aerial waypoint head whose waypoints the demonstration controller tracks, as ViNT's are.
//
// One step per query (7 commands apart): the deterministic state h_k = GRU(h_{k−1}, [z_{k−1},
// a_{k−1}]) with a_{k−1} the chunk flown since the last view; spatiotemporal fusion, h_k attending
// over the view's ResNet feature-map patches, gives e_k; the prior p(z_k | h_k) and the posterior
// q(z_k | h_k, e_k) are diagonal Gaussians of `latent` dims. The memory is a bank of memory_slots
// keys and values (learned initial contents, evolved per episode): a read attends, by cosine
// similarity, over the memory_top_k nearest keys of a query from [h_k, z_k]; a write moves the
// nearest slot's key and value towards [h_k, z_k]'s key and value by memory_rate (EMA).
// The waypoint head reads [h_k, z_k, read, goal token, state token]; the goal token is a
// ResNet over the view stacked with the goal view (zero unless m^g = 1), the state token carries
// [s̃, m^p, m^g].
//
// Training runs the recurrence over the example's context views (baseline.context of them, with
// the chunks flown between) and the current view, from a zero state and the initial bank. Loss:
// waypoint MSE + state_kl_weight · KL(q ‖ p) averaged over the steps. Terms: waypoints, kl. In
// flight the state and the bank carry over from query to query until reset, with z the
// posterior's mean.
#pragma once

#include "policy/baselines/bc.h"

namespace skytopia::policy::baselines {

class NavmorphNetwork : public Network {
 public:
  explicit NavmorphNetwork(const Config& config);
  std::vector<std::string> terms() const override { return {"waypoints", "kl"}; }
  std::vector<torch::Tensor> losses(const BatchTensors& batch, const TrainConfig& t) override;
  torch::Tensor act(const BatchTensors& observation, const Normalizer& n, core::Rng* rng) override;
  void reset() override { flight_ = {}; }
  int64_t query_flops(int image_size, bool goal_view) const override;

  /// What the recurrence carries from step to step: h, z, the bank's keys and values.
  struct Memory {
    torch::Tensor h, z, keys, values;
  };
  /// The state before the first step for a batch of `n`.
  Memory initial(int64_t n) const;
  /// One step: `view` [B, 3, S, S] after `chunk` [B, 7, 3] was flown. Returns the KL of the step
  /// [B] and the bank's read [B, width]; `sample` draws z from the posterior, else its mean.
  std::pair<torch::Tensor, torch::Tensor> step(Memory* m, const torch::Tensor& view,
                                               const torch::Tensor& chunk, bool sample);
  /// Waypoints [B, W, 2] from the state after the current view, and that step's read.
  torch::Tensor waypoints(const Memory& m, const torch::Tensor& read, const BatchTensors& o);

 private:
  BaselineConfig config_;
  ResNet18 cnn_{nullptr}, goal_cnn_{nullptr};
  torch::nn::Conv2d patches_{nullptr};  ///< feature map → width
  torch::nn::GRUCell gru_{nullptr};
  torch::nn::Linear fuse_query_{nullptr}, prior_{nullptr}, posterior_{nullptr};
  torch::nn::Linear memory_query_{nullptr}, memory_key_{nullptr}, memory_value_{nullptr};
  torch::nn::Linear goal_in_{nullptr}, state_in_{nullptr};
  torch::nn::Sequential head_{nullptr};
  torch::Tensor initial_keys_, initial_values_;
  Memory flight_;             ///< in flight: the state after the last query (undefined: none)
  torch::Tensor last_chunk_;  ///< in flight: the chunk flown since the last view, normalised
};

}  // namespace skytopia::policy::baselines
