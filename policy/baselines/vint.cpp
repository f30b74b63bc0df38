#include "policy/baselines/vint.h"

#include "engine/core/error.h"
#include "engine/nav/waypoint_tracker.h"
#include "policy/flops.h"

namespace skytopia::policy::baselines {
namespace {

namespace nn = torch::nn;

nn::Sequential mlp(int in, int hidden, int out) {
  return nn::Sequential(nn::Linear(in, hidden), nn::ReLU(), nn::Linear(hidden, out));
}

}  // namespace

ContextEncoderImpl::ContextEncoderImpl(const Config& config)
    : frames(config.baseline.context), width(config.baseline.width) {
  const BaselineConfig& b = config.baseline;
  cnn = register_module("cnn", ResNet18(b.cnn_width));
  goal_cnn = register_module("goal_cnn", ResNet18(b.cnn_width, 6));
  view_in = register_module("view_in", nn::Linear(cnn->features(), width));
  goal_in = register_module("goal_in", nn::Linear(goal_cnn->features(), width));
  state_in = register_module("state_in", nn::Linear(kS + 2, width));
  position = register_parameter("position", torch::randn({1, frames + 3, width}) * 0.02);
  blocks = register_module("blocks", nn::ModuleList());
  for (int i = 0; i < b.layers; ++i) blocks->push_back(Block(width, b.heads));
  norm = register_module("norm", nn::LayerNorm(nn::LayerNormOptions({width})));
}

torch::Tensor ContextEncoderImpl::forward(const BatchTensors& o, const torch::Tensor& context) {
  SKY_DEMAND(frames == 0 || (context.defined() && context.size(1) == frames));
  const torch::Tensor views =
      frames > 0 ? torch::cat({context, o.view.unsqueeze(1)}, 1) : o.view.unsqueeze(1);
  return pool(o, tokens(views));
}

torch::Tensor ContextEncoderImpl::tokens(const torch::Tensor& views) {
  return view_in(cnn(views.flatten(0, 1))).view({views.size(0), views.size(1), width});
}

torch::Tensor ContextEncoderImpl::flight(const BatchTensors& o) {
  SKY_DEMAND(o.view.size(0) == 1);
  const torch::Tensor token = tokens(o.view.unsqueeze(1));
  while (static_cast<int>(history_.size()) < frames) history_.push_back(token);
  std::vector<torch::Tensor> all(history_.begin(), history_.end());
  all.push_back(token);
  if (frames > 0) {
    history_.push_back(token);
    history_.pop_front();
  }
  return pool(o, torch::cat(all, 1));
}

torch::Tensor ContextEncoderImpl::pool(const BatchTensors& o, const torch::Tensor& view_tokens) {
  const int64_t n = o.view.size(0);
  torch::Tensor goal_token = torch::zeros({n, 1, width});
  torch::Tensor goal_valid = torch::zeros({n, 1}, torch::kBool);
  if (o.goal_view.defined()) {
    goal_token = goal_in(goal_cnn(torch::cat({o.view, o.goal_view}, 1))).unsqueeze(1);
    goal_valid = o.modes.slice(1, 1, 2) > 0.5f;
  }
  const torch::Tensor state_token = state_in(torch::cat({o.state, o.modes}, 1)).unsqueeze(1);
  torch::Tensor x = torch::cat({view_tokens, goal_token, state_token}, 1) + position;
  const torch::Tensor valid = torch::cat(
      {torch::ones({n, frames + 1}, torch::kBool), goal_valid, torch::ones({n, 1}, torch::kBool)},
      1);
  const int64_t t = valid.size(1);
  const torch::Tensor mask = valid.view({n, 1, 1, t}).expand({n, 1, t, t});
  for (const auto& block : *blocks) x = block->as<Block>()->forward(x, mask);
  const torch::Tensor weight = valid.unsqueeze(-1).to(torch::kFloat);
  return (norm(x) * weight).sum(1) / weight.sum(1);
}

int64_t ContextEncoderImpl::flops(int image_size, bool goal_view) const {
  int64_t f = cnn->flops(image_size) + linear_flops(1, cnn->features(), width);
  if (goal_view) f += goal_cnn->flops(image_size) + linear_flops(1, goal_cnn->features(), width);
  f += linear_flops(1, kS + 2, width);
  return f + static_cast<int64_t>(blocks->size()) * block_flops(frames + 3, width);
}

torch::Tensor tracked_chunk(const torch::Tensor& waypoints, double spacing_s, const Normalizer& n) {
  const torch::Tensor w = waypoints.to(torch::kFloat).contiguous();
  std::vector<torch::Tensor> rows;
  for (int64_t r = 0; r < w.size(0); ++r) {
    std::vector<Eigen::Vector2f> path;
    for (int64_t k = 0; k < w.size(1); ++k)
      path.emplace_back(w[r][k][0].item<float>(), w[r][k][1].item<float>());
    rows.push_back(unit_commands(nav::track_waypoints(path, static_cast<float>(spacing_s), kN), n));
  }
  return torch::stack(rows);
}

torch::Tensor distance_loss(const torch::Tensor& predicted, const BatchTensors& batch) {
  const torch::Tensor image_goal = batch.modes.select(1, 1);
  const torch::Tensor count = image_goal.sum();
  if (count.item<float>() < 0.5f) return torch::zeros({});
  return ((predicted - batch.goal_time).pow(2) * image_goal).sum() / count;
}

VintNetwork::VintNetwork(const Config& config) : config_(config.baseline) {
  encoder_ = register_module("encoder", ContextEncoder(config));
  waypoint_head_ = register_module("waypoint_head",
                                   mlp(config_.width, config_.mlp_hidden, 2 * config_.waypoints));
  distance_head_ = register_module("distance_head", mlp(config_.width, config_.mlp_hidden, 1));
}

int64_t VintNetwork::query_flops(int image_size, bool goal_view) const {
  return encoder_->flops(image_size, goal_view) +
         linear_flops(1, config_.width, config_.mlp_hidden) +
         linear_flops(1, config_.mlp_hidden, 2 * config_.waypoints);
}

std::pair<torch::Tensor, torch::Tensor> VintNetwork::forward(const BatchTensors& o,
                                                             const torch::Tensor& context) {
  const torch::Tensor c = encoder_(o, context);
  return {waypoints(c), distance_head_->forward(c).squeeze(1)};
}

torch::Tensor VintNetwork::waypoints(const torch::Tensor& c) {
  return waypoint_head_->forward(c).view({-1, config_.waypoints, 2});
}

std::vector<torch::Tensor> VintNetwork::losses(const BatchTensors& batch, const TrainConfig&) {
  const auto [waypoints, distance] = forward(batch, batch.context);
  const torch::Tensor w = (waypoints - batch.waypoints).pow(2).mean();
  const torch::Tensor d = distance_loss(distance, batch);
  return {w + config_.distance_weight * d, w, d};
}

torch::Tensor VintNetwork::act(const BatchTensors& o, const Normalizer& n, core::Rng*) {
  const torch::Tensor c = o.context.defined() ? encoder_(o, o.context) : encoder_->flight(o);
  return tracked_chunk(waypoints(c), config_.waypoint_spacing_s, n);
}

}  // namespace skytopia::policy::baselines
