#include "policy/baselines/bc.h"

#include "policy/flops.h"

namespace skytopia::policy::baselines {
namespace {

namespace nn = torch::nn;

nn::GroupNorm group_norm(int channels) {
  return nn::GroupNorm(nn::GroupNormOptions(std::min(8, channels), channels));
}

nn::Conv2d conv(int in, int out, int kernel, int stride) {
  return nn::Conv2d(
      nn::Conv2dOptions(in, out, kernel).stride(stride).padding(kernel / 2).bias(false));
}

}  // namespace

BasicBlockImpl::BasicBlockImpl(int in, int out, int stride)
    : conv1(register_module("conv1", conv(in, out, 3, stride))),
      conv2(register_module("conv2", conv(out, out, 3, 1))),
      norm1(register_module("norm1", group_norm(out))),
      norm2(register_module("norm2", group_norm(out))) {
  if (in != out || stride != 1) {
    project = register_module("project", conv(in, out, 1, stride));
    project_norm = register_module("project_norm", group_norm(out));
  }
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = torch::relu(norm1(conv1(x)));
  y = norm2(conv2(y));
  return torch::relu(y + (project ? project_norm(project(x)) : x));
}

ResNet18Impl::ResNet18Impl(int width_, int channels_)
    : width(width_),
      channels(channels_),
      stem(register_module("stem", conv(channels_, width_, 3, 1))),
      stem_norm(register_module("stem_norm", group_norm(width_))),
      stages(register_module("stages", nn::Sequential())) {
  int in = width;
  for (int stage = 0; stage < 4; ++stage) {
    const int out = width << stage;
    stages->push_back(BasicBlock(in, out, stage == 0 ? 1 : 2));
    stages->push_back(BasicBlock(out, out, 1));
    in = out;
  }
}

int ResNet18Impl::map_side(int image_size) {
  int side = image_size;
  for (int i = 0; i < 3; ++i) side = (side + 1) / 2;
  return side;
}

int64_t ResNet18Impl::flops(int image_size) const {
  int64_t side = image_size;
  int64_t f = conv_flops(side * side, channels, width, 9);
  int in = width;
  for (int stage = 0; stage < 4; ++stage) {
    const int out = width << stage;
    if (stage > 0) side = (side + 1) / 2;  // a stride-2, 3×3 convolution with padding 1
    const int64_t at = side * side;
    f += conv_flops(at, in, out, 9) + 3 * conv_flops(at, out, out, 9);
    if (in != out || stage > 0) f += conv_flops(at, in, out, 1);
    in = out;
  }
  return f;
}

torch::Tensor ResNet18Impl::feature_map(const torch::Tensor& image) {
  return stages->forward(torch::relu(stem_norm(stem(image * 2 - 1))));
}

BcNetwork::BcNetwork(const Config& config) : config_(config.baseline) {
  const BaselineConfig& b = config_;
  cnn_ = register_module("cnn", ResNet18(b.cnn_width));
  const int in = 2 * cnn_->features() + kS + 2;
  mlp_ = register_module("mlp", nn::Sequential(nn::Linear(in, b.mlp_hidden), nn::ReLU(),
                                               nn::Linear(b.mlp_hidden, b.mlp_hidden), nn::ReLU(),
                                               nn::Linear(b.mlp_hidden, kN * kA)));
}

torch::Tensor BcNetwork::forward(const BatchTensors& o) {
  const torch::Tensor view = cnn_(o.view);
  // The goal view's features where m^g = 1, zeros elsewhere (and when no example has one).
  const torch::Tensor goal =
      o.goal_view.defined() ? cnn_(o.goal_view) * o.modes.slice(1, 1, 2) : torch::zeros_like(view);
  const torch::Tensor fused = torch::cat({view, goal, o.state, o.modes}, 1);
  return mlp_->forward(fused).view({-1, kN, kA});
}

int64_t BcNetwork::query_flops(int image_size, bool goal_view) const {
  const int64_t h = config_.mlp_hidden;
  return (goal_view ? 2 : 1) * cnn_->flops(image_size) +
         linear_flops(1, 2 * cnn_->features() + kS + 2, h) + linear_flops(1, h, h) +
         linear_flops(1, h, kN * kA);
}

std::vector<torch::Tensor> BcNetwork::losses(const BatchTensors& batch, const TrainConfig&) {
  const torch::Tensor act = (forward(batch) - batch.actions).pow(2).mean();
  return {act, act};
}

torch::Tensor BcNetwork::act(const BatchTensors& observation, const Normalizer&, core::Rng*) {
  return forward(observation);
}

}  // namespace skytopia::policy::baselines
