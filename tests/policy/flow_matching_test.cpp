// Flow matching: the τ distribution, the Euler sampler, inpainting, and why the paper uses it —
// it fits a bimodal target where a regression head collapses to the mean.
#include "policy/flow_matching.h"

#include <gtest/gtest.h>

namespace skytopia::policy {
namespace {

TEST(SampleTau, StaysInRangeWithTheBetaMean) {
  torch::manual_seed(0);
  const torch::Tensor tau = sample_tau(20000, 1.5, 1.0, 0.999);
  EXPECT_GE(tau.min().item<float>(), 0.f);
  EXPECT_LE(tau.max().item<float>(), 0.999f);
  // E[u] = 1.5 / 2.5 = 0.6, so E[τ] = 0.999 · 0.4.
  EXPECT_NEAR(tau.mean().item<float>(), 0.3996f, 0.01f);
}

TEST(IntegrateFlow, FollowsAnExactFieldToItsTarget) {
  // The field of the straight path from x to A: v = (A − x) / (1 − τ). Euler is exact on it.
  const torch::Tensor target = torch::tensor({0.5f, -0.25f, 1.f}).view({1, 3, 1});
  const VelocityField v = [&](const torch::Tensor& x, const torch::Tensor& tau) {
    return (target - x) / (1 - tau.view({-1, 1, 1}));
  };
  const torch::Tensor out = integrate_flow(v, torch::randn({1, 3, 1}), 4);
  EXPECT_TRUE(torch::allclose(out, target, 1e-5, 1e-6));
}

TEST(IntegrateFlow, InpaintingKeepsTheFrozenPrefixExactly) {
  torch::manual_seed(1);
  const VelocityField v = [](const torch::Tensor& x, const torch::Tensor&) { return -x; };
  const torch::Tensor noise = torch::randn({2, 7, 3});
  const torch::Tensor frozen = torch::randn({2, 2, 3});
  const torch::Tensor out = integrate_flow(v, noise, 4, frozen);
  EXPECT_TRUE(torch::allclose(out.slice(1, 0, 2), frozen, 1e-6, 1e-6));
  const torch::Tensor free = integrate_flow(v, noise, 4);
  EXPECT_TRUE(torch::allclose(out.slice(1, 2, 7), free.slice(1, 2, 7)));  // −x is independent
}

// A 1-D target with modes at −1 and +1.
torch::Tensor bimodal(int64_t n) {
  return torch::where(torch::rand({n, 1}) < 0.5, -1.f, 1.f) + 0.05 * torch::randn({n, 1});
}

TEST(FlowMatching, FitsABimodalTargetWhereRegressionCollapses) {
  torch::manual_seed(2);
  torch::nn::Sequential field(torch::nn::Linear(2, 64), torch::nn::SiLU(),
                              torch::nn::Linear(64, 64), torch::nn::SiLU(),
                              torch::nn::Linear(64, 1));
  const VelocityField v = [&](const torch::Tensor& x, const torch::Tensor& tau) {
    return field->forward(torch::cat({x, tau.unsqueeze(1)}, 1));
  };
  torch::optim::Adam adam(field->parameters(), torch::optim::AdamOptions(3e-3));
  for (int step = 0; step < 800; ++step) {
    const torch::Tensor a = bimodal(256);
    const torch::Tensor loss =
        flow_matching_loss(v, a, sample_tau(256, 1.5, 1.0, 0.999), torch::randn_like(a));
    adam.zero_grad();
    loss.backward();
    adam.step();
  }
  // A regression head given the same (absent) condition: the L2 optimum is the mean.
  torch::Tensor bias = torch::zeros({1}, torch::requires_grad());
  torch::optim::Adam fit({bias}, torch::optim::AdamOptions(3e-2));
  for (int step = 0; step < 300; ++step) {
    const torch::Tensor loss = (bias - bimodal(256)).pow(2).mean();
    fit.zero_grad();
    loss.backward();
    fit.step();
  }
  torch::NoGradGuard no_grad;
  const torch::Tensor samples = integrate_flow(v, torch::randn({2000, 1}), 4);
  // Samples crowd around both modes, and far fewer lie at the mean between them: 4 Euler steps
  // leave a thin bridge, so the density is compared over equal widths (0.5 each).
  auto share = [&](const torch::Tensor& in) { return in.to(torch::kFloat).mean().item<float>(); };
  const float near_modes = share((samples.abs() - 1).abs() < 0.25) / 2;  // two windows
  const float at_mean = share(samples.abs() < 0.25);
  const float positive = (samples > 0).to(torch::kFloat).mean().item<float>();
  EXPECT_GT(near_modes, 2 * at_mean);
  EXPECT_GT(2 * near_modes, 0.5f);
  EXPECT_GT(positive, 0.3f);
  EXPECT_LT(positive, 0.7f);
  EXPECT_LT(std::abs(bias.item<float>()), 0.2f);  // between the modes, where no sample lies
}

}  // namespace
}  // namespace skytopia::policy
