#include "policy/baselines/act.h"

#include <cmath>

#include "policy/flops.h"

namespace skytopia::policy::baselines {
namespace {

namespace nn = torch::nn;

torch::Tensor learned(nn::Module* m, const std::string& name, std::vector<int64_t> shape) {
  return m->register_parameter(name, torch::randn(shape) * 0.02);
}

// [B, T] validity → the [B, 1, T, T] key mask Block and attention take.
torch::Tensor key_mask(const torch::Tensor& valid) {
  const int64_t b = valid.size(0), t = valid.size(1);
  return valid.view({b, 1, 1, t}).expand({b, 1, t, t});
}

}  // namespace

DecoderBlockImpl::DecoderBlockImpl(int width, int heads_) : heads(heads_) {
  self = register_module("self", Block(width, heads));
  norm_q = register_module("norm_q", nn::LayerNorm(nn::LayerNormOptions({width})));
  norm_m = register_module("norm_m", nn::LayerNorm(nn::LayerNormOptions({width})));
  q = register_module("q", nn::Linear(width, width));
  kv = register_module("kv", nn::Linear(width, 2 * width));
  out = register_module("out", nn::Linear(width, width));
}

torch::Tensor DecoderBlockImpl::forward(torch::Tensor x, const torch::Tensor& memory,
                                        const torch::Tensor& memory_mask) {
  const std::vector<torch::Tensor> k_v = kv(norm_m(memory)).chunk(2, -1);
  x = x + out(attention(q(norm_q(x)), k_v[0], k_v[1], heads, memory_mask));
  return self(x);
}

ActNetwork::ActNetwork(const Config& config) : config_(config.baseline) {
  const BaselineConfig& b = config_;
  const int side = ResNet18Impl::map_side(config.model.image_size), tokens = side * side;
  cnn_ = register_module("cnn", ResNet18(b.cnn_width));
  project_ =
      register_module("project", nn::Conv2d(nn::Conv2dOptions(cnn_->features(), b.width, 1)));
  view_position_ = learned(this, "view_position", {1, tokens, b.width});
  goal_position_ = learned(this, "goal_position", {1, tokens, b.width});
  queries_ = learned(this, "queries", {1, kN, b.width});
  query_position_ = learned(this, "query_position", {1, kN, b.width});
  state_in_ = register_module("state_in", nn::Linear(kS + 2, b.width));
  latent_in_ = register_module("latent_in", nn::Linear(b.latent, b.width));
  action_out_ = register_module("action_out", nn::Linear(b.width, kA));
  final_norm_ = register_module("final_norm", nn::LayerNorm(nn::LayerNormOptions({b.width})));
  encoder_ = register_module("encoder", nn::ModuleList());
  decoder_ = register_module("decoder", nn::ModuleList());
  posterior_blocks_ = register_module("posterior_blocks", nn::ModuleList());
  for (int i = 0; i < b.layers; ++i) {
    encoder_->push_back(Block(b.width, b.heads));
    decoder_->push_back(DecoderBlock(b.width, b.heads));
    posterior_blocks_->push_back(Block(b.width, b.heads));
  }
  cls_ = learned(this, "cls", {1, 1, b.width});
  posterior_position_ = learned(this, "posterior_position", {1, 2 + kN, b.width});
  posterior_state_ = register_module("posterior_state", nn::Linear(kS, b.width));
  posterior_action_ = register_module("posterior_action", nn::Linear(kA, b.width));
  posterior_out_ = register_module("posterior_out", nn::Linear(b.width, 2 * b.latent));
}

int64_t ActNetwork::query_flops(int image_size, bool goal_view) const {
  const int64_t w = config_.width, side = ResNet18Impl::map_side(image_size),
                views = goal_view ? 2 : 1;
  const int64_t tokens = views * side * side + 2;
  int64_t f = views * (cnn_->flops(image_size) + conv_flops(side * side, cnn_->features(), w, 1));
  f += linear_flops(1, kS + 2, w) + linear_flops(1, config_.latent, w);
  f += config_.layers * block_flops(tokens, w);
  f += config_.layers *
       (linear_flops(kN, w, w) + linear_flops(tokens, w, 2 * w) + attention_flops(kN, tokens, w) +
        linear_flops(kN, w, w) + block_flops(kN, w));
  return f + linear_flops(kN, w, kA);
}

std::pair<torch::Tensor, torch::Tensor> ActNetwork::posterior(const torch::Tensor& actions,
                                                              const torch::Tensor& state) {
  const int64_t n = actions.size(0);
  torch::Tensor x = torch::cat({cls_.expand({n, 1, config_.width}),
                                posterior_state_(state).unsqueeze(1), posterior_action_(actions)},
                               1) +
                    posterior_position_;
  for (const auto& block : *posterior_blocks_) x = block->as<Block>()->forward(x);
  const std::vector<torch::Tensor> stats = posterior_out_(x.select(1, 0)).chunk(2, -1);
  return {stats[0], stats[1]};
}

torch::Tensor ActNetwork::decode(const BatchTensors& o, const torch::Tensor& z) {
  const int64_t n = o.view.size(0);
  auto tokens = [&](const torch::Tensor& image) {
    return project_(cnn_->feature_map(image)).flatten(2).transpose(1, 2);  // [B, T, W]
  };
  std::vector<torch::Tensor> parts = {tokens(o.view) + view_position_};
  std::vector<torch::Tensor> valid = {torch::ones({n, view_position_.size(1)}, torch::kBool)};
  if (o.goal_view.defined()) {
    // Goal tokens only where m^g = 1: masked out of every key elsewhere.
    parts.push_back(tokens(o.goal_view) + goal_position_);
    valid.push_back((o.modes.slice(1, 1, 2) > 0.5f).expand({n, goal_position_.size(1)}));
  }
  parts.push_back(state_in_(torch::cat({o.state, o.modes}, 1)).unsqueeze(1));
  parts.push_back(latent_in_(z).unsqueeze(1));
  valid.push_back(torch::ones({n, 2}, torch::kBool));
  torch::Tensor memory = torch::cat(parts, 1);
  const torch::Tensor keys = torch::cat(valid, 1);
  const torch::Tensor mask = key_mask(keys);
  for (const auto& block : *encoder_) memory = block->as<Block>()->forward(memory, mask);

  const torch::Tensor memory_mask = keys.view({n, 1, 1, keys.size(1)});
  torch::Tensor x = (queries_ + query_position_).expand({n, kN, config_.width});
  for (const auto& block : *decoder_)
    x = block->as<DecoderBlock>()->forward(x, memory, memory_mask);
  return action_out_(final_norm_(x));
}

std::vector<torch::Tensor> ActNetwork::losses(const BatchTensors& batch, const TrainConfig&) {
  const auto [mean, log_var] = posterior(batch.actions, batch.state);
  const torch::Tensor z = mean + torch::exp(0.5 * log_var) * torch::randn_like(mean);
  const torch::Tensor act = (decode(batch, z) - batch.actions).abs().mean();
  const torch::Tensor kl = (-0.5 * (1 + log_var - mean.pow(2) - log_var.exp())).sum(1).mean();
  return {act + config_.kl_weight * kl, act, kl};
}

torch::Tensor ActNetwork::act(const BatchTensors& observation, const Normalizer&, core::Rng*) {
  const int64_t n = observation.view.size(0);
  torch::Tensor chunk = decode(observation, torch::zeros({n, config_.latent}));
  if (n != 1) return chunk;  // ensembling is per episode: batches are decoded as they are
  history_.emplace_back(chunk[0].clone(), 0);
  // Each of the next `stride` commands: the mean of every chunk that predicted it, the oldest
  // weighted most.
  const int stride = config_.ensemble_stride;
  torch::Tensor out = chunk.clone();
  for (int j = 0; j < stride; ++j) {
    torch::Tensor sum = torch::zeros({kA});
    double weights = 0;
    int i = 0;
    for (const auto& [c, used] : history_) {
      if (used + j >= kN) continue;
      const double w = std::exp(-config_.ensemble_decay * i++);
      sum += w * c[used + j];
      weights += w;
    }
    out[0][j] = sum / weights;
  }
  for (auto& entry : history_) entry.second += stride;
  while (!history_.empty() && history_.front().second >= kN) history_.pop_front();
  return out;
}

}  // namespace skytopia::policy::baselines
