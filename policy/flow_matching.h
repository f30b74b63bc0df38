// Conditional flow matching for action chunks (paper, "Conditional flow-matching action head"):
// the training target and the Euler sampler, independent of any network.
//
//   torch::Tensor tau = policy::sample_tau(n, 1.5, 1.0, 0.999);    // τ = s·(1 − u), u ~ Beta
//   torch::Tensor loss = policy::flow_matching_loss(velocity, actions, tau, noise);
//   torch::Tensor chunk = policy::integrate_flow(velocity, noise, 4);   // ε at τ = 0 → A at τ = 1
//
// `velocity(x, tau)` is the learned field v(A^τ, τ | condition), x [B, ...], tau [B].
#pragma once

#include <torch/torch.h>

#include <functional>

namespace skytopia::policy {

using VelocityField =
    std::function<torch::Tensor(const torch::Tensor& x, const torch::Tensor& tau)>;

/// n interpolation times τ = s·(1 − u) with u ~ Beta(alpha, beta): in [0, s], weighted towards
/// the noise end τ = 0 for alpha > beta. (The paper writes (s − u)/s, which leaves [0, 1] for
/// u > s; DESIGN.md, Policy, explains the choice.)
torch::Tensor sample_tau(int64_t n, double alpha, double beta, double s);

/// Mean over elements of ‖v(A^τ, τ) − (A − ε)‖², with A^τ = (1 − τ)ε + τA.
/// actions, noise [B, ...]; tau [B].
torch::Tensor flow_matching_loss(const VelocityField& velocity, const torch::Tensor& actions,
                                 const torch::Tensor& tau, const torch::Tensor& noise);

/// `steps` Euler steps of dx/dτ = v(x, τ) from x = noise at τ = 0 to τ = 1.
///
/// Inpainting (real-time chunking): when `frozen` [B, F, ...] is given, the first F entries along
/// dimension 1 are held on the straight path from their noise to `frozen` at every step, so the
/// rest of the chunk is generated to continue them, and they are exactly `frozen` at the end.
torch::Tensor integrate_flow(const VelocityField& velocity, const torch::Tensor& noise, int steps,
                             const torch::Tensor& frozen = {});

}  // namespace skytopia::policy
