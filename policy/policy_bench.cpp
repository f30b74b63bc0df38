#include "policy/policy_bench.h"

#include <algorithm>
#include <chrono>

#include "policy/checkpoint.h"
#include "policy/deployed.h"
#include "policy/flops.h"
#include "policy/threads.h"

namespace skytopia::policy {
namespace {

int64_t count(const std::vector<torch::Tensor>& params) {
  int64_t n = 0;
  for (const torch::Tensor& p : params) n += p.numel();
  return n;
}

}  // namespace

std::pair<double, double> latency_ms(const std::function<void()>& query, int warmup,
                                     int iterations) {
  for (int i = 0; i < warmup; ++i) query();
  std::vector<double> ms;
  for (int i = 0; i < iterations; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    query();
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  auto at = [&](double q) { return ms[std::min(ms.size() - 1, size_t(q * ms.size()))]; };
  return {at(0.5), at(0.95)};
}

PolicyBench bench_policy(const Config& config, const PolicyBenchOptions& o) {
  set_threads(o.threads);
  torch::manual_seed(0);
  const ModelConfig& m = config.model;
  SkytopiaModel full(m);
  if (!o.checkpoint.empty()) load_checkpoint(o.checkpoint, full);
  full->eval();
  // The deployed policy holds only the control pathway: copy it out of the full model.
  DeployedPolicy deployed(config, Normalizer{});
  {
    torch::NoGradGuard no_grad;
    auto copy = [](torch::nn::Module& from, torch::nn::Module& to) {
      auto dst = to.named_parameters();
      for (const auto& p : from.named_parameters()) dst[p.key()].copy_(p.value());
    };
    copy(*full->backbone, *deployed.backbone());
    copy(*full->head, *deployed.head());
  }
  const int64_t deployed_params =
      count(deployed.backbone()->parameters()) + count(deployed.head()->parameters());
  const int64_t full_params = count(full->parameters());

  torch::InferenceMode inference;
  const int s = m.image_size;
  const torch::Tensor view = torch::rand({1, 3, s, s}), goal = torch::rand({1, 3, s, s});
  const torch::Tensor clip = torch::rand({1, ModelConfig::kClipFrames, 3, s, s});
  const torch::Tensor state = torch::randn({1, ModelConfig::kStateDims});
  const torch::Tensor noise = torch::randn({1, ModelConfig::kChunk, ModelConfig::kActionDims});

  PolicyBench out;
  out.config_name = config.name;
  for (bool image : {false, true}) {
    const torch::Tensor g = image ? goal : torch::Tensor();
    const torch::Tensor modes = torch::tensor({image ? 0.f : 1.f, image ? 1.f : 0.f}).view({1, 2});
    const QueryFlops flops = query_flops(m, image);
    const auto [d50, d95] =
        latency_ms([&] { deployed.chunk(view, g, state, modes, noise); }, o.warmup, o.iterations);
    // The full model's query: the same control path with z^p in the pass, plus f_φ, P_ψ, Q_ξ.
    const auto [f50, f95] = latency_ms(
        [&] {
          const BackboneOutput z = full->backbone(view, g, state, modes, full->prediction_queries);
          generate_chunk(full->head, z.control, state, modes, noise);
          const torch::Tensor h = full->encoder(clip);
          const torch::Tensor next =
              full->forward_head(h.slice(1, 0, ModelConfig::kTransitions), z.prediction);
          full->inverse_head(h.slice(1, 0, ModelConfig::kTransitions), next);
        },
        o.warmup, o.iterations);
    const std::string mode = image ? "image" : "point";
    out.rows.push_back({"deployed", mode, deployed_params, flops.deployed(), d50, d95});
    out.rows.push_back({"full", mode, full_params, flops.full(), f50, f95});
  }
  return out;
}

}  // namespace skytopia::policy
