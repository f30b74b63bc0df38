#include "policy/optical_flow.h"

#include "engine/core/error.h"

namespace skytopia::policy {
namespace {

namespace F = torch::nn::functional;

// Grey [N, 1, S, S], blurred by a separable [1 4 6 4 1]/16 filter with edge replication.
torch::Tensor grey_blurred(const torch::Tensor& rgb) {
  const torch::Tensor tap = torch::tensor({1.f, 4.f, 6.f, 4.f, 1.f}) / 16.f;
  torch::Tensor g =
      F::pad(rgb.mean(1, true), F::PadFuncOptions({2, 2, 2, 2}).mode(torch::kReplicate));
  g = F::conv2d(g, tap.view({1, 1, 1, 5}));
  return F::conv2d(g, tap.view({1, 1, 5, 1}));
}

struct Gradients {
  torch::Tensor ix, iy, it;  // [N, 1, S, S]
};

// Central differences of the mean frame (one-sided at the border) and the frame difference.
Gradients gradients(const torch::Tensor& from, const torch::Tensor& to) {
  const torch::Tensor a = grey_blurred(from), b = grey_blurred(to);
  const torch::Tensor m =
      F::pad(0.5 * (a + b), F::PadFuncOptions({1, 1, 1, 1}).mode(torch::kReplicate));
  const torch::Tensor kx = torch::tensor({-0.5f, 0.f, 0.5f});
  return {F::conv2d(m.slice(2, 1, -1), kx.view({1, 1, 1, 3})),
          F::conv2d(m.slice(3, 1, -1), kx.view({1, 1, 3, 1})), b - a};
}

// Solves min ‖J·a + r‖² per sample, J [N, P, D], r [N, P] → a [N, D], with a small ridge so that
// a textureless frame gives 0 instead of a singular system.
torch::Tensor least_squares(const torch::Tensor& j, const torch::Tensor& r) {
  const torch::Tensor jt = j.transpose(1, 2);
  const torch::Tensor gram = jt.bmm(j) + 1e-6 * j.size(1) * torch::eye(j.size(2)).unsqueeze(0);
  return torch::linalg_solve(gram, -jt.bmm(r.unsqueeze(2))).squeeze(2);
}

torch::Tensor cell_flow(const Gradients& g, int grid) {
  const int64_t n = g.ix.size(0), s = g.ix.size(2);
  if (grid < 1 || s % grid != 0)
    throw core::InputError("optical flow", "a " + std::to_string(s) + "² frame has no " +
                                               std::to_string(grid) + "² grid of cells");
  auto sum = [&](const torch::Tensor& t) {  // per cell, [N, grid²]
    return F::avg_pool2d(t, F::AvgPool2dFuncOptions(s / grid)).reshape({n, grid * grid});
  };
  const torch::Tensor xx = sum(g.ix * g.ix), xy = sum(g.ix * g.iy), yy = sum(g.iy * g.iy);
  const torch::Tensor xt = sum(g.ix * g.it), yt = sum(g.iy * g.it);
  // The 2×2 normal equations in closed form. The ridge (a mean squared gradient of about 1/300
  // per pixel) keeps a flat cell's quantisation noise from reading as motion.
  const torch::Tensor a = xx + 1e-5, d = yy + 1e-5;
  const torch::Tensor det = a * d - xy * xy;
  return torch::stack({-(d * xt - xy * yt) / det, -(a * yt - xy * xt) / det}, 2);
}

}  // namespace

TransitionFrames transition_frames(const torch::Tensor& clip) {
  const int64_t s = clip.size(3);
  return {clip.slice(1, 0, 2 * kK, 2).reshape({-1, 3, s, s}),
          clip.slice(1, 2, 2 * kK + 2, 2).reshape({-1, 3, s, s})};
}

torch::Tensor cell_flow(const torch::Tensor& from, const torch::Tensor& to, int grid) {
  torch::NoGradGuard no_grad;
  return cell_flow(gradients(from, to), grid);
}

torch::Tensor global_flow(const torch::Tensor& from, const torch::Tensor& to) {
  torch::NoGradGuard no_grad;
  const Gradients g = gradients(from, to);
  const int64_t n = g.ix.size(0), s = g.ix.size(2);
  const torch::Tensor coord = torch::linspace(-1, 1, s);
  const torch::Tensor x = coord.view({1, 1, 1, s}), y = coord.view({1, 1, s, 1});
  const torch::Tensor j =
      torch::stack({g.ix, g.ix * x, g.ix * y, g.iy, g.iy * x, g.iy * y}, 4).reshape({n, s * s, 6});
  const torch::Tensor affine = least_squares(j, g.it.reshape({n, s * s}));
  return torch::cat({affine, cell_flow(g, 2).reshape({n, 8})}, 1);
}

}  // namespace skytopia::policy
