// A monocular depth network: one RGB view in, the expected depth of each of its pixels out, in
// the units of Batch::depth (log(1 + d) / log(1 + 25.5 m); 1 is the sky or farther). The renderer
// gives that target for free while collecting; at flight time the camera is the only input. The
// reactive rule flown on its output (policy/mono_depth_agent.h) is a navigator that sees.
//
//   policy::DepthNet net(policy::DepthNetConfig{.image_size = 64});
//   torch::Tensor depth = net(view);   // [B, 3, S, S] RGB in [0, 1] → [B, S, S] in [0, 1]
//   policy::save_depth_net("runs/depth/depth.pt", net, meta);   // policy/checkpoint.h
//
// A small U-Net: a full-resolution convolution, four stride-2 stages down to S/16 (whose 3×3
// convolutions see the whole view, so the floor line and the horizon reach every pixel), and three
// stages back up to S/2 that each add the skip at their resolution; the last 1×1 convolution is
// resized to S. Every convolution is followed by batch norm and a ReLU.
#pragma once

#include <torch/torch.h>

namespace skytopia::policy {

struct DepthNetConfig {
  int image_size = 64;  ///< S, a multiple of 16
  int width = 16;       ///< channels at full resolution; ×2 at each stage down, to 8× at S/8
};

struct DepthNetImpl : torch::nn::Module {
  explicit DepthNetImpl(const DepthNetConfig& config);
  /// view [B, 3, S, S] in [0, 1] → [B, S, S] in [0, 1].
  torch::Tensor forward(const torch::Tensor& view);
  DepthNetConfig config;
  torch::nn::Sequential full{nullptr}, half{nullptr}, quarter{nullptr}, eighth{nullptr},
      sixteenth{nullptr};
  torch::nn::Sequential up_eighth{nullptr}, up_quarter{nullptr}, up_half{nullptr};
  torch::nn::Conv2d out{nullptr};
};
TORCH_MODULE(DepthNet);

/// Multiply-accumulates of one forward pass on one view, ×2 for FLOPs.
int64_t depth_net_macs(const DepthNetConfig& config);

}  // namespace skytopia::policy
