#include "policy/model.h"

#include <cmath>

namespace skytopia::policy {
namespace {

constexpr int kExtraStateInputs = 2;  // m^p, m^g beside the 13-d state
constexpr int kGoalDim = 6;           // the goal vector's first dim within the state

torch::Tensor small_random(std::vector<int64_t> shape) { return torch::randn(shape) * 0.02; }

torch::nn::LayerNorm plain_norm(int width) {
  return torch::nn::LayerNorm(
      torch::nn::LayerNormOptions({width}).elementwise_affine(false).eps(1e-6));
}

// x·(1 + scale) + shift with [B, W] modulation broadcast over tokens.
torch::Tensor modulate(const torch::Tensor& x, const torch::Tensor& shift,
                       const torch::Tensor& scale) {
  return x * (1 + scale.unsqueeze(1)) + shift.unsqueeze(1);
}

}  // namespace

torch::Tensor attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                        int heads, const torch::Tensor& mask) {
  const int64_t b = q.size(0), tq = q.size(1), tk = k.size(1), w = q.size(2);
  const int64_t dh = w / heads;
  auto split = [&](const torch::Tensor& x, int64_t t) {
    return x.view({b, t, heads, dh}).transpose(1, 2);  // [B, H, T, dh]
  };
  torch::Tensor scores =
      torch::matmul(split(q, tq), split(k, tk).transpose(-2, -1)) / std::sqrt(double(dh));
  if (mask.defined()) scores = scores.masked_fill(mask.logical_not(), -INFINITY);
  torch::Tensor out = torch::matmul(torch::softmax(scores, -1), split(v, tk));
  return out.transpose(1, 2).reshape({b, tq, w});
}

BlockImpl::BlockImpl(int width, int heads_) : heads(heads_) {
  norm1 = register_module("norm1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({width})));
  norm2 = register_module("norm2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({width})));
  qkv = register_module("qkv", torch::nn::Linear(width, 3 * width));
  out = register_module("out", torch::nn::Linear(width, width));
  fc1 = register_module("fc1", torch::nn::Linear(width, 4 * width));
  fc2 = register_module("fc2", torch::nn::Linear(4 * width, width));
}

torch::Tensor BlockImpl::forward(torch::Tensor x, const torch::Tensor& mask) {
  std::vector<torch::Tensor> p = qkv(norm1(x)).chunk(3, -1);
  x = x + out(attention(p[0], p[1], p[2], heads, mask));
  return x + fc2(torch::gelu(fc1(norm2(x))));
}

BackboneImpl::BackboneImpl(const ModelConfig& c) : config(c) {
  const int d = c.width;
  if (c.conv_stem) {
    const std::vector<int> ch = c.stem_channels();
    stem = register_module("stem", torch::nn::Sequential());
    for (size_t k = 0; k + 1 < ch.size(); ++k) {
      if (k > 0) stem->push_back(torch::nn::GELU());
      stem->push_back(
          torch::nn::Conv2d(torch::nn::Conv2dOptions(ch[k], ch[k + 1], 3).stride(2).padding(1)));
    }
  } else {
    patchify = register_module(
        "patchify", torch::nn::Conv2d(torch::nn::Conv2dOptions(3, d, c.patch).stride(c.patch)));
  }
  view_position = register_parameter("view_position", small_random({1, c.view_tokens(), d}));
  goal_position = register_parameter("goal_position", small_random({1, c.view_tokens(), d}));
  view_type = register_parameter("view_type", small_random({1, 1, d}));
  goal_type = register_parameter("goal_type", small_random({1, 1, d}));
  control_queries = register_parameter("control_queries", small_random({1, c.control_queries, d}));
  state_in = register_module("state_in",
                             torch::nn::Linear(ModelConfig::kStateDims + kExtraStateInputs, d));
  blocks = register_module("blocks", torch::nn::ModuleList());
  for (int i = 0; i < c.layers; ++i) blocks->push_back(Block(d, c.heads));
  norm = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({d})));
  if (c.stacked_goal)  // last, so that without it the weights are drawn as before
    goal_patchify =
        register_module("goal_patchify",
                        torch::nn::Conv2d(torch::nn::Conv2dOptions(6, d, c.patch).stride(c.patch)));
}

BackboneOutput BackboneImpl::forward(const torch::Tensor& view, const torch::Tensor& goal_view,
                                     const torch::Tensor& state, const torch::Tensor& modes,
                                     const torch::Tensor& prediction_queries) {
  const int64_t b = view.size(0);
  auto tokens = [&](const torch::Tensor& image) {
    const torch::Tensor map = config.conv_stem ? stem->forward(image) : patchify(image);
    return map.flatten(2).transpose(1, 2);  // [B, S²/P², D]
  };
  std::vector<torch::Tensor> parts = {tokens(view) + view_position + view_type};
  int64_t goal_tokens = 0;
  if (goal_view.defined()) {
    torch::Tensor g =
        config.stacked_goal
            ? goal_patchify(torch::cat({goal_view, view}, 1)).flatten(2).transpose(1, 2)
            : tokens(goal_view);
    g = config.pooled_goal ? g.mean(1, /*keepdim=*/true) + goal_type
                           : g + goal_position + goal_type;
    goal_tokens = g.size(1);
    parts.push_back(g);
  }
  parts.push_back(state_in(torch::cat({state, modes}, -1)).unsqueeze(1));
  const int64_t context = view_position.size(1) + goal_tokens + 1;
  const int64_t nc = control_queries.size(1);
  parts.push_back(control_queries.expand({b, -1, -1}));
  const int64_t np = prediction_queries.defined() ? prediction_queries.size(1) : 0;
  if (np > 0) parts.push_back(prediction_queries.expand({b, -1, -1}));
  torch::Tensor x = torch::cat(parts, 1);
  const int64_t t = x.size(1);

  // Everyone sees the context; each query group also sees itself, never the other.
  torch::Tensor mask = torch::zeros({t, t}, torch::kBool);
  mask.slice(1, 0, context).fill_(true);
  mask.slice(0, context, context + nc).slice(1, context, context + nc).fill_(true);
  if (np > 0) mask.slice(0, context + nc, t).slice(1, context + nc, t).fill_(true);
  if (goal_tokens > 0) {
    // A goal view an example does not have is masked out of every key.
    const int64_t g0 = view_position.size(1);
    torch::Tensor keys = torch::ones({b, t}, torch::kBool);
    keys.slice(1, g0, g0 + goal_tokens)
        .copy_((modes.select(1, 1) > 0.5f).unsqueeze(1).expand({b, goal_tokens}));
    mask = mask.view({1, 1, t, t}) & keys.view({b, 1, 1, t});
  }
  for (const auto& block : *blocks) x = block->as<Block>()->forward(x, mask);
  x = norm(x);
  BackboneOutput z;
  z.control = x.slice(1, context, context + nc);
  z.view = x.slice(1, 0, view_position.size(1));
  if (np > 0) z.prediction = x.slice(1, context + nc, t);
  return z;
}

VideoEncoderImpl::VideoEncoderImpl(const ModelConfig& c) : config(c) {
  const int dh = c.encoder_width;
  tubelets = register_module(
      "tubelets",
      torch::nn::Conv3d(
          torch::nn::Conv3dOptions(3, dh, {ModelConfig::kTubelet, c.encoder_patch, c.encoder_patch})
              .stride({ModelConfig::kTubelet, c.encoder_patch, c.encoder_patch})));
  position = register_parameter("position",
                                small_random({1, ModelConfig::kStates * c.latent_tokens(), dh}));
  blocks = register_module("blocks", torch::nn::ModuleList());
  for (int i = 0; i < c.encoder_layers; ++i) blocks->push_back(Block(dh, c.heads));
  norm = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({dh})));
}

torch::Tensor VideoEncoderImpl::forward(const torch::Tensor& clip) {
  const int64_t b = clip.size(0);
  torch::Tensor x = tubelets(clip.permute({0, 2, 1, 3, 4}));  // [B, Dh, 4, S/Pe, S/Pe]
  x = x.flatten(2).transpose(1, 2) + position;                // [B, 4·L, Dh]
  for (const auto& block : *blocks) x = block->as<Block>()->forward(x);
  return norm(x).view({b, ModelConfig::kStates, config.latent_tokens(), config.encoder_width});
}

ForwardHeadImpl::ForwardHeadImpl(const ModelConfig& c) : config(c) {
  const int d = c.width;
  latent_in = register_module("latent_in", torch::nn::Linear(c.encoder_width, d));
  token_in = register_module("token_in", torch::nn::Linear(d, d));
  latent_out = register_module("latent_out", torch::nn::Linear(d, c.encoder_width));
  position = register_parameter(
      "position", small_random({1, kK * (c.latent_tokens() + c.queries_per_transition), d}));
  blocks = register_module("blocks", torch::nn::ModuleList());
  for (int i = 0; i < c.forward_layers; ++i) blocks->push_back(Block(d, c.heads));
  norm = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({d})));
}

torch::Tensor ForwardHeadImpl::window_mask(int windows, int tokens_per_window) {
  torch::Tensor window = torch::arange(windows * tokens_per_window) / tokens_per_window;
  window = window.floor();
  return window.unsqueeze(0) <= window.unsqueeze(1);  // [query, key]: key window ≤ query window
}

torch::Tensor ForwardHeadImpl::forward(const torch::Tensor& h, const torch::Tensor& prediction) {
  const int64_t b = h.size(0);
  const int l = config.latent_tokens(), q = config.queries_per_transition;
  torch::Tensor x = torch::cat({latent_in(h), token_in(prediction).view({b, kK, q, config.width})},
                               2);  // [B, K, L+8, D]
  x = x.view({b, kK * (l + q), config.width}) + position;
  const torch::Tensor mask = window_mask(kK, l + q);
  for (const auto& block : *blocks) x = block->as<Block>()->forward(x, mask);
  x = norm(x).view({b, kK, l + q, config.width}).slice(2, 0, l);
  return h + latent_out(x);  // ĥ_{k+1} as a change from h_k
}

InverseHeadImpl::InverseHeadImpl(const ModelConfig& c) {
  fc1 = register_module("fc1", torch::nn::Linear(2 * c.encoder_width, c.inverse_hidden));
  fc2 = register_module(
      "fc2", torch::nn::Linear(c.inverse_hidden, ModelConfig::kTubelet * ModelConfig::kActionDims));
}

torch::Tensor InverseHeadImpl::forward(const torch::Tensor& h, const torch::Tensor& h_next) {
  const torch::Tensor pair = torch::cat({h.mean(2), h_next.mean(2)}, -1);  // [B, K, 2·Dh]
  return fc2(torch::gelu(fc1(pair))).view({h.size(0), -1, ModelConfig::kActionDims});
}

GoalPoseHeadImpl::GoalPoseHeadImpl(const ModelConfig& c) {
  fc1 = register_module("fc1", torch::nn::Linear(c.width, c.inverse_hidden));
  fc2 = register_module("fc2", torch::nn::Linear(c.inverse_hidden, 3));
}

torch::Tensor GoalPoseHeadImpl::forward(const torch::Tensor& control) {
  return fc2(torch::gelu(fc1(control.mean(1))));
}

DepthHeadImpl::DepthHeadImpl(const ModelConfig& c) : grid(c.image_size / c.patch), patch(c.patch) {
  out = register_module("out", torch::nn::Linear(c.width, c.patch * c.patch));
}

torch::Tensor DepthHeadImpl::forward(const torch::Tensor& view_tokens) {
  const int64_t b = view_tokens.size(0);
  // [B, g·g, P·P] → [B, g, g, P, P] → [B, g, P, g, P] → [B, S, S], row-major like the patches.
  return torch::sigmoid(out(view_tokens))
      .reshape({b, grid, grid, patch, patch})
      .permute({0, 1, 3, 2, 4})
      .reshape({b, grid * patch, grid * patch});
}

torch::Tensor time_features(const torch::Tensor& tau, int width) {
  const int half = width / 2;
  const torch::Tensor freqs =
      torch::exp(-std::log(10000.0) * torch::arange(half, torch::kFloat) / half);
  const torch::Tensor args = (tau * 1000).unsqueeze(1) * freqs.unsqueeze(0);
  return torch::cat({torch::sin(args), torch::cos(args)}, 1);
}

ActionHeadImpl::ActionHeadImpl(const ModelConfig& c) : config(c) {
  const int w = c.head_width;
  action_in = register_module("action_in", torch::nn::Linear(ModelConfig::kActionDims, w));
  context_in = register_module("context_in", torch::nn::Linear(c.width, w));
  position = register_parameter("position", small_random({1, ModelConfig::kChunk, w}));
  time_mlp = register_module(
      "time_mlp",
      torch::nn::Sequential(torch::nn::Linear(w, w), torch::nn::SiLU(), torch::nn::Linear(w, w)));
  state_mlp = register_module(
      "state_mlp",
      torch::nn::Sequential(torch::nn::Linear(ModelConfig::kStateDims + kExtraStateInputs, w),
                            torch::nn::SiLU(), torch::nn::Linear(w, w)));
  for (int i = 0; i < c.head_layers; ++i) {
    const std::string p = "layer" + std::to_string(i) + "_";
    Layer l;
    l.norm1 = register_module(p + "norm1", plain_norm(w));
    l.norm2 = register_module(p + "norm2", plain_norm(w));
    l.norm3 = register_module(p + "norm3", plain_norm(w));
    l.qkv = register_module(p + "qkv", torch::nn::Linear(w, 3 * w));
    l.self_out = register_module(p + "self_out", torch::nn::Linear(w, w));
    l.q = register_module(p + "q", torch::nn::Linear(w, w));
    l.kv = register_module(p + "kv", torch::nn::Linear(w, 2 * w));
    l.cross_out = register_module(p + "cross_out", torch::nn::Linear(w, w));
    l.fc1 = register_module(p + "fc1", torch::nn::Linear(w, 4 * w));
    l.fc2 = register_module(p + "fc2", torch::nn::Linear(4 * w, w));
    // adaLN-Zero: every residual branch starts closed.
    l.modulation = register_module(p + "modulation", torch::nn::Linear(w, 9 * w));
    torch::nn::init::zeros_(l.modulation->weight);
    torch::nn::init::zeros_(l.modulation->bias);
    layers.push_back(l);
  }
  final_norm = register_module("final_norm", plain_norm(w));
  final_modulation = register_module("final_modulation", torch::nn::Linear(w, 2 * w));
  torch::nn::init::zeros_(final_modulation->weight);
  torch::nn::init::zeros_(final_modulation->bias);
  action_out = register_module("action_out", torch::nn::Linear(w, ModelConfig::kActionDims));
  torch::nn::init::zeros_(action_out->weight);
  torch::nn::init::zeros_(action_out->bias);
}

torch::Tensor ActionHeadImpl::condition(const torch::Tensor& state,
                                        const torch::Tensor& modes) const {
  if (config.head_goal) return torch::cat({state, modes}, -1);
  torch::Tensor s = state.clone();
  s.slice(1, kGoalDim, kGoalDim + 3).zero_();  // the goal vector, as policy_state places it
  return torch::cat({s, torch::zeros_like(modes)}, -1);
}

torch::Tensor ActionHeadImpl::forward(const torch::Tensor& x_in, const torch::Tensor& tau,
                                      const torch::Tensor& control, const torch::Tensor& state,
                                      const torch::Tensor& modes) {
  const int heads = config.heads;
  // Several noise samples may share one condition: the condition's work is done once per
  // condition and repeated, not once per sample.
  const int64_t samples = x_in.size(0) / control.size(0);
  auto repeat = [&](const torch::Tensor& t) {
    return samples == 1 ? t : t.repeat_interleave(samples, 0);
  };
  torch::Tensor x = action_in(x_in) + position;  // [B·m, 7, W]
  const torch::Tensor c = torch::silu(time_mlp->forward(time_features(tau, config.head_width)) +
                                      repeat(state_mlp->forward(condition(state, modes))));
  const torch::Tensor context = context_in(control);  // [B, 32, W]
  for (Layer& l : layers) {
    const std::vector<torch::Tensor> m = l.modulation(c).chunk(9, -1);
    std::vector<torch::Tensor> p = l.qkv(modulate(l.norm1(x), m[0], m[1])).chunk(3, -1);
    x = x + m[2].unsqueeze(1) * l.self_out(attention(p[0], p[1], p[2], heads, {}));
    const std::vector<torch::Tensor> kv = l.kv(context).chunk(2, -1);
    const torch::Tensor q = l.q(modulate(l.norm2(x), m[3], m[4]));
    x = x + m[5].unsqueeze(1) * l.cross_out(attention(q, repeat(kv[0]), repeat(kv[1]), heads, {}));
    const torch::Tensor h = modulate(l.norm3(x), m[6], m[7]);
    x = x + m[8].unsqueeze(1) * l.fc2(torch::gelu(l.fc1(h)));
  }
  const std::vector<torch::Tensor> f = final_modulation(c).chunk(2, -1);
  return action_out(modulate(final_norm(x), f[0], f[1]));
}

SkytopiaModelImpl::SkytopiaModelImpl(const ModelConfig& c) : config(c) {
  backbone = register_module("backbone", Backbone(c));
  prediction_queries = register_parameter(
      "prediction_queries", small_random({1, kK * c.queries_per_transition, c.width}));
  encoder = register_module("encoder", VideoEncoder(c));
  for (torch::Tensor& p : encoder->parameters()) p.requires_grad_(false);
  forward_head = register_module("forward_head", ForwardHead(c));
  inverse_head = register_module("inverse_head", InverseHead(c));
  head = register_module("head", ActionHead(c));
  goal_head = register_module("goal_head", GoalPoseHead(c));
  depth_head = register_module("depth_head", DepthHead(c));
}

}  // namespace skytopia::policy
