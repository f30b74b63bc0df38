#include "policy/flops.h"

namespace skytopia::policy {
namespace {

constexpr int64_t kStateInputs = ModelConfig::kStateDims + 2;

int64_t backbone_flops(const ModelConfig& m, bool goal_view, bool prediction) {
  const int64_t goal_tokens = goal_view ? (m.pooled_goal ? 1 : m.view_tokens()) : 0;
  const int64_t tokens = m.view_tokens() + goal_tokens + 1 + m.control_queries +
                         (prediction ? ModelConfig::kTransitions * m.queries_per_transition : 0);
  int64_t view = linear_flops(m.view_tokens(), 3 * m.patch * m.patch, m.width);
  if (m.conv_stem) {
    const std::vector<int> ch = m.stem_channels();
    view = 0;
    for (size_t k = 0; k + 1 < ch.size(); ++k) {
      const int64_t side = m.image_size >> (k + 1);
      view += conv_flops(side * side, ch[k], ch[k + 1], 9);
    }
  }
  int64_t f = view;
  if (goal_view)
    f += m.stacked_goal ? linear_flops(m.view_tokens(), 6 * m.patch * m.patch, m.width) : view;
  f += linear_flops(1, kStateInputs, m.width);
  f += m.layers * block_flops(tokens, m.width);
  return f;
}

}  // namespace

int64_t linear_flops(int64_t tokens, int64_t in, int64_t out) { return 2 * tokens * in * out; }
// Two products of Tq × Tk × W multiply-adds.
int64_t attention_flops(int64_t queries, int64_t keys, int64_t width) {
  return 4 * queries * keys * width;
}
int64_t conv_flops(int64_t outputs, int64_t in, int64_t out, int64_t taps) {
  return 2 * outputs * in * out * taps;
}

int64_t block_flops(int64_t t, int64_t w) {
  return linear_flops(t, w, 3 * w) + attention_flops(t, t, w) + linear_flops(t, w, w) +
         linear_flops(t, w, 4 * w) + linear_flops(t, 4 * w, w);
}

QueryFlops query_flops(const ModelConfig& m, bool goal_view) {
  QueryFlops f;
  f.backbone_control = backbone_flops(m, goal_view, false);
  f.backbone_prediction = backbone_flops(m, goal_view, true) - f.backbone_control;

  const int64_t l = m.latent_tokens(), dh = m.encoder_width, d = m.width;
  const int64_t states = ModelConfig::kStates, k = ModelConfig::kTransitions;
  f.encoder =
      linear_flops(states * l, 3 * ModelConfig::kTubelet * m.encoder_patch * m.encoder_patch, dh) +
      m.encoder_layers * block_flops(states * l, dh);

  const int64_t q = m.queries_per_transition;
  f.forward_head = linear_flops(k * l, dh, d) + linear_flops(k * q, d, d) +
                   m.forward_layers * block_flops(k * (l + q), d) + linear_flops(k * l, d, dh);
  f.inverse_head =
      linear_flops(k, 2 * dh, m.inverse_hidden) +
      linear_flops(k, m.inverse_hidden, ModelConfig::kTubelet * ModelConfig::kActionDims);

  const int64_t w = m.head_width, n = ModelConfig::kChunk, c = m.control_queries;
  int64_t step = linear_flops(n, ModelConfig::kActionDims, w) + linear_flops(c, d, w) +
                 2 * linear_flops(1, w, w) + linear_flops(1, kStateInputs, w) +
                 linear_flops(1, w, w);
  const int64_t layer = linear_flops(1, w, 9 * w) + linear_flops(n, w, 3 * w) +
                        attention_flops(n, n, w) + linear_flops(n, w, w) + linear_flops(n, w, w) +
                        linear_flops(c, w, 2 * w) + attention_flops(n, c, w) +
                        linear_flops(n, w, w) + linear_flops(n, w, 4 * w) +
                        linear_flops(n, 4 * w, w);
  step += m.head_layers * layer + linear_flops(1, w, 2 * w) +
          linear_flops(n, w, ModelConfig::kActionDims);
  f.head_step = step;
  f.head_steps = m.head == HeadKind::kFlow ? m.flow_steps : 1;
  return f;
}

}  // namespace skytopia::policy
