// BC (paper, Baselines): behaviour cloning. A ResNet-18-style CNN encodes the view and, with the
// same weights, the goal view; an MLP fuses both with the state and the goal-mode flags and
// regresses the 7-command chunk under mean squared error.
//
// Sizes: a 3×3 stem, then 4 stages of 2 basic blocks with cnn_width·(1, 2, 4, 8) channels and
// strides (1, 2, 2, 2), global average pooling; GroupNorm in place of BatchNorm, because inference
// runs on batches of one and a training batch mixes examples with and without a goal view. The MLP
// has two hidden layers of mlp_hidden units.
#pragma once

#include "policy/baselines/network.h"

namespace skytopia::policy::baselines {

/// Two 3×3 convolutions with a residual connection (a 1×1 projection when the shape changes).
struct BasicBlockImpl : torch::nn::Module {
  BasicBlockImpl(int in, int out, int stride);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr}, project{nullptr};
  torch::nn::GroupNorm norm1{nullptr}, norm2{nullptr}, project_norm{nullptr};
};
TORCH_MODULE(BasicBlock);

/// [B, C, S, S] in [0, 1] → [B, 8·width] features; C = `channels` (3, or 6 for a view stacked
/// with its goal view, as ViNT's goal encoder takes them).
struct ResNet18Impl : torch::nn::Module {
  explicit ResNet18Impl(int width, int channels = 3);
  /// The last stage's map [B, 8·width, S/8, S/8], before pooling.
  torch::Tensor feature_map(const torch::Tensor& image);
  torch::Tensor forward(const torch::Tensor& image) { return feature_map(image).mean({2, 3}); }
  int features() const { return 8 * width; }
  /// The side of feature_map() for an image_size² image: the stem keeps the size, three stride-2
  /// stages halve it, rounding up.
  static int map_side(int image_size);
  /// FLOPs of forward() on one image_size² image.
  int64_t flops(int image_size) const;
  int width, channels;
  torch::nn::Conv2d stem{nullptr};
  torch::nn::GroupNorm stem_norm{nullptr};
  torch::nn::Sequential stages{nullptr};
};
TORCH_MODULE(ResNet18);

class BcNetwork : public Network {
 public:
  explicit BcNetwork(const Config& config);
  std::vector<std::string> terms() const override { return {"act"}; }
  std::vector<torch::Tensor> losses(const BatchTensors& batch, const TrainConfig& t) override;
  torch::Tensor act(const BatchTensors& observation, const Normalizer& n, core::Rng* rng) override;
  int64_t query_flops(int image_size, bool goal_view) const override;
  /// The regressed chunk [B, 7, 3].
  torch::Tensor forward(const BatchTensors& observation);

 private:
  BaselineConfig config_;
  ResNet18 cnn_{nullptr};
  torch::nn::Sequential mlp_{nullptr};
};

}  // namespace skytopia::policy::baselines
