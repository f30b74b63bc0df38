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
// waypoint MSE + state_kl_weight · KL(q ‖ p) averaged over the steps. Terms: waypoints, kl.
// With probability history_dropout an example's chunks are zeroed (in training only).
// In flight each query runs that same recurrence, from the zero state and the initial bank, over
// the last baseline.context queries' views and the chunks flown after them (the first view with
// zero chunks standing in before there are enough, as training pads a flight's start), with z the
// posterior's mean: flight sees what training saw. (The first trained run carried the state and
// the bank over the whole episode, hundreds of steps where training saw context + 1; without
// history_dropout it hovered near the start either way: docs/experiments/2026-12-v1-baselines.md.)
#pragma once

#include <deque>
#include <utility>
#include <vector>

#include "policy/baselines/bc.h"

namespace skytopia::policy::baselines {

class NavmorphNetwork : public Network {
 public:
  explicit NavmorphNetwork(const Config& config);
  std::vector<std::string> terms() const override { return {"waypoints", "kl"}; }
  std::vector<torch::Tensor> losses(const BatchTensors& batch, const TrainConfig& t) override;
  torch::Tensor act(const BatchTensors& observation, const Normalizer& n, core::Rng* rng) override;
  void reset() override { history_.clear(); }
  int64_t query_flops(int image_size, bool goal_view) const override;

  /// What the recurrence carries from step to step: h, z, the bank's keys and values.
  struct Memory {
    torch::Tensor h, z, keys, values;
  };
  /// The state before the first step for a batch of `n`.
  Memory initial(int64_t n) const;
  /// A view [B, 3, S, S] as the fusion's patches [B, P, width], computed once per view.
  torch::Tensor patches(const torch::Tensor& view);
  /// One step: the view (its `patches`) after `chunk` [B, 7, 3] was flown. Returns the KL of the
  /// step [B] and the bank's read [B, width]; `sample` draws z from the posterior, else its mean.
  std::pair<torch::Tensor, torch::Tensor> step(Memory* m, const torch::Tensor& patches,
                                               const torch::Tensor& chunk, bool sample);
  struct Rollout {
    Memory memory;           ///< after the last view
    torch::Tensor kl, read;  ///< the KL summed over the steps [B]; the last step's read
  };
  /// The recurrence from initial(): views[0], then views[i] after chunks[i − 1] was flown, for
  /// the views' patches oldest first (the current view last; chunks has one fewer).
  Rollout roll_out(const std::vector<torch::Tensor>& views,
                   const std::vector<torch::Tensor>& chunks, bool sample);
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
  /// In flight: the last `context` queries' patches, oldest first, and the normalised chunk flown
  /// after each.
  std::deque<std::pair<torch::Tensor, torch::Tensor>> history_;
};

}  // namespace skytopia::policy::baselines
