#include "policy/flow_matching.h"

namespace skytopia::policy {
namespace {

// [B] → [B, 1, 1, ...] to broadcast against x.
torch::Tensor per_row(const torch::Tensor& tau, const torch::Tensor& like) {
  std::vector<int64_t> shape(like.dim(), 1);
  shape[0] = tau.size(0);
  return tau.view(shape);
}

}  // namespace

torch::Tensor sample_tau(int64_t n, double alpha, double beta, double s) {
  const torch::Tensor a = torch::_standard_gamma(torch::full({n}, alpha, torch::kDouble));
  const torch::Tensor b = torch::_standard_gamma(torch::full({n}, beta, torch::kDouble));
  const torch::Tensor u = a / (a + b);
  return (s * (1 - u)).to(torch::kFloat);
}

torch::Tensor flow_matching_loss(const VelocityField& velocity, const torch::Tensor& actions,
                                 const torch::Tensor& tau, const torch::Tensor& noise) {
  const torch::Tensor t = per_row(tau, actions);
  const torch::Tensor x = (1 - t) * noise + t * actions;
  return (velocity(x, tau) - (actions - noise)).pow(2).mean();
}

torch::Tensor integrate_flow(const VelocityField& velocity, const torch::Tensor& noise, int steps,
                             const torch::Tensor& frozen) {
  const int64_t f = frozen.defined() ? frozen.size(1) : 0;
  auto hold = [&](torch::Tensor x, float tau) {
    if (f > 0) x.slice(1, 0, f).copy_((1 - tau) * noise.slice(1, 0, f) + tau * frozen);
    return x;
  };
  torch::Tensor x = hold(noise.clone(), 0.f);
  const float dt = 1.f / steps;
  for (int i = 0; i < steps; ++i) {
    const float tau = i * dt;
    x = x + dt * velocity(x, torch::full({x.size(0)}, tau));
    x = hold(x, tau + dt);
  }
  return x;
}

}  // namespace skytopia::policy
