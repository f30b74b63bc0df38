// The deployed policy (paper, Eq. "deploy"): the backbone's control pathway and the action head,
// nothing else. Â_t = v_ω(· | B^c_θ(V_t, s̃_t), s_t), integrated from noise in 4 Euler steps.
//
//   policy::DeployedPolicy p = policy::DeployedPolicy::load("assets/policy/skytopia.pt");
//   torch::Tensor chunk = p.chunk(view, goal_view, state, modes, noise);   // [1, 7, 3] in [-1, 1]
//
// `control_chunk` runs the same computation on a full training model, with its prediction queries
// in the pass; a test holds the two to the same actions.
#pragma once

#include <string>

#include "policy/checkpoint.h"
#include "policy/model.h"

namespace skytopia::policy {

/// Integrates the action head from `noise` [B, 7, 3] given z^c; `frozen` [B, F, 3] inpaints the
/// first F commands (real-time chunking). A regression head ignores noise and frozen.
torch::Tensor generate_chunk(ActionHead& head, const torch::Tensor& control,
                             const torch::Tensor& state, const torch::Tensor& modes,
                             const torch::Tensor& noise, const torch::Tensor& frozen = {});

/// The full model's control path: backbone with its prediction queries, then the head.
torch::Tensor control_chunk(SkytopiaModel& model, const torch::Tensor& view,
                            const torch::Tensor& goal_view, const torch::Tensor& state,
                            const torch::Tensor& modes, const torch::Tensor& noise,
                            const torch::Tensor& frozen = {});

class DeployedPolicy {
 public:
  /// Reads the backbone and the head from a full or deployed checkpoint.
  static DeployedPolicy load(const std::string& path);
  /// A fresh, untrained one (tests, bench).
  DeployedPolicy(const Config& config, const Normalizer& normalizer);

  /// view [B, 3, S, S]; goal_view undefined unless image goal; state [B, 13] from policy_state;
  /// modes [B, 2]; noise [B, 7, 3] → normalised chunk [B, 7, 3].
  torch::Tensor chunk(const torch::Tensor& view, const torch::Tensor& goal_view,
                      const torch::Tensor& state, const torch::Tensor& modes,
                      const torch::Tensor& noise, const torch::Tensor& frozen = {});

  const Config& config() const { return config_; }
  const Normalizer& normalizer() const { return normalizer_; }
  Backbone& backbone() { return backbone_; }
  ActionHead& head() { return head_; }

 private:
  Config config_;
  Normalizer normalizer_;
  Backbone backbone_{nullptr};
  ActionHead head_{nullptr};
};

}  // namespace skytopia::policy
