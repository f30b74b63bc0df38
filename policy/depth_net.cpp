#include "policy/depth_net.h"

#include "engine/core/error.h"

namespace skytopia::policy {
namespace {

namespace nn = torch::nn;
namespace F = torch::nn::functional;

nn::Sequential conv(int in, int out, int stride) {
  return nn::Sequential(
      nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(stride).padding(1).bias(false)),
      nn::BatchNorm2d(out), nn::ReLU());
}

// A stride-2 convolution, then one at the new resolution.
nn::Sequential down(int in, int out) {
  nn::Sequential s = conv(in, out, 2);
  const nn::Sequential then = conv(out, out, 1);
  for (const auto& m : *then) s->push_back(m);
  return s;
}

torch::Tensor upsampled(const torch::Tensor& x, int size) {
  return F::interpolate(x, F::InterpolateFuncOptions()
                               .size(std::vector<int64_t>{size, size})
                               .mode(torch::kBilinear)
                               .align_corners(false));
}

}  // namespace

DepthNetImpl::DepthNetImpl(const DepthNetConfig& c) : config(c) {
  if (c.image_size < 16 || c.image_size % 16 != 0 || c.width < 1)
    throw core::InputError("depth net", "needs an image size that is a multiple of 16 and a width");
  const int w = c.width;
  full = register_module("full", conv(3, w, 1));
  half = register_module("half", down(w, 2 * w));
  quarter = register_module("quarter", down(2 * w, 4 * w));
  eighth = register_module("eighth", down(4 * w, 8 * w));
  sixteenth = register_module("sixteenth", down(8 * w, 8 * w));
  up_eighth = register_module("up_eighth", conv(16 * w, 4 * w, 1));
  up_quarter = register_module("up_quarter", conv(8 * w, 2 * w, 1));
  up_half = register_module("up_half", conv(4 * w, w, 1));
  out = register_module("out", nn::Conv2d(nn::Conv2dOptions(w, 1, 1)));
}

torch::Tensor DepthNetImpl::forward(const torch::Tensor& view) {
  const int s = config.image_size;
  const torch::Tensor h2 = half->forward(full->forward(view));
  const torch::Tensor h4 = quarter->forward(h2);
  const torch::Tensor h8 = eighth->forward(h4);
  const torch::Tensor h16 = sixteenth->forward(h8);
  torch::Tensor x = up_eighth->forward(torch::cat({upsampled(h16, s / 8), h8}, 1));
  x = up_quarter->forward(torch::cat({upsampled(x, s / 4), h4}, 1));
  x = up_half->forward(torch::cat({upsampled(x, s / 2), h2}, 1));
  return torch::sigmoid(upsampled(out->forward(x), s)).squeeze(1);
}

int64_t depth_net_macs(const DepthNetConfig& c) {
  const int64_t w = c.width;
  auto at = [&](int divisor, int64_t in, int64_t out, int64_t kernel = 9) {
    const int64_t side = c.image_size / divisor;
    return side * side * in * out * kernel;
  };
  return at(1, 3, w) + at(2, w, 2 * w) + at(2, 2 * w, 2 * w) + at(4, 2 * w, 4 * w) +
         at(4, 4 * w, 4 * w) + at(8, 4 * w, 8 * w) + at(8, 8 * w, 8 * w) + at(16, 8 * w, 8 * w) +
         at(16, 8 * w, 8 * w) + at(8, 16 * w, 4 * w) + at(4, 8 * w, 2 * w) + at(2, 4 * w, w) +
         at(2, w, 1, 1);
}

}  // namespace skytopia::policy
