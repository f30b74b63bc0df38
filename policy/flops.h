// FLOPs per policy query, counted from the architecture (one multiply-add is 2 FLOPs, as in the
// paper). Attention is counted dense, as it is computed: masks do not skip work.
//
//   policy::QueryFlops f = policy::query_flops(config.model, /*goal_view=*/true);
//   double saved = 1 - double(f.deployed()) / f.full();   // the paper's 59.4 %
//
// The deployed query is the backbone's control pathway (no z^p) and `flow_steps` evaluations of
// the action head. The full model's query adds what training runs beside it: the z^p queries in
// the backbone pass, f_φ on the 8-frame clip, P_ψ and Q_ξ.
#pragma once

#include <cstdint>

#include "policy/config.h"

namespace skytopia::policy {

struct QueryFlops {
  int64_t backbone_control = 0;     ///< backbone pass without z^p
  int64_t backbone_prediction = 0;  ///< what z^p adds to that pass
  int64_t encoder = 0;              ///< f_φ
  int64_t forward_head = 0;         ///< P_ψ
  int64_t inverse_head = 0;         ///< Q_ξ
  int64_t head_step = 0;            ///< one evaluation of v_ω
  int head_steps = 0;               ///< Euler steps (1 for a regression head)

  int64_t deployed() const { return backbone_control + head_steps * head_step; }
  int64_t full() const {
    return deployed() + backbone_prediction + encoder + forward_head + inverse_head;
  }
};

/// A linear map of `tokens` rows from `in` to `out` features.
int64_t linear_flops(int64_t tokens, int64_t in, int64_t out);
/// Attention scores q·kᵀ and the weighted sum of v for `queries` over `keys` of `width`.
int64_t attention_flops(int64_t queries, int64_t keys, int64_t width);
/// A convolution with `outputs` output positions, `in` → `out` channels and `taps` kernel taps
/// (k² in 2-D, k in 1-D).
int64_t conv_flops(int64_t outputs, int64_t in, int64_t out, int64_t taps);
/// FLOPs of one pre-norm transformer block over `tokens` tokens of `width`.
int64_t block_flops(int64_t tokens, int64_t width);
QueryFlops query_flops(const ModelConfig& m, bool goal_view);

}  // namespace skytopia::policy
