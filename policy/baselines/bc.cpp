#include "policy/baselines/bc.h"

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

ResNet18Impl::ResNet18Impl(int width_, int channels)
    : width(width_),
      stem(register_module("stem", conv(channels, width_, 3, 1))),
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

torch::Tensor ResNet18Impl::feature_map(const torch::Tensor& image) {
  return stages->forward(torch::relu(stem_norm(stem(image * 2 - 1))));
}

BcNetwork::BcNetwork(const Config& config) {
  const BaselineConfig& b = config.baseline;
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

std::vector<torch::Tensor> BcNetwork::losses(const BatchTensors& batch, const TrainConfig&) {
  const torch::Tensor act = (forward(batch) - batch.actions).pow(2).mean();
  return {act, act};
}

torch::Tensor BcNetwork::act(const BatchTensors& observation, const Normalizer&, core::Rng*) {
  return forward(observation);
}

}  // namespace skytopia::policy::baselines
