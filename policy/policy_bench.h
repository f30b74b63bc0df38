// `skytopia bench policy`: parameters, FLOPs per query and latency of the deployed policy against
// the full training model, for point-goal and image-goal queries. Baselines have their own rows
// (policy/baselines/baselines.h, bench_network), timed the same way.
//
//   policy::PolicyBench b = policy::bench_policy(config, {.iterations = 50, .threads = 1});
//   for (const policy::PolicyBenchRow& r : b.rows) ...
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "policy/config.h"

namespace skytopia::policy {

struct PolicyBenchOptions {
  std::string checkpoint{};  ///< weights to time (they do not change the cost); empty: random
  int iterations = 50;
  int warmup = 5;
  int threads = 1;  ///< torch intra-op threads
};

struct PolicyBenchRow {
  std::string model;  ///< "deployed" or "full"
  std::string goal;   ///< "point" or "image"
  int64_t parameters = 0;
  int64_t flops = 0;  ///< per query
  double p50_ms = 0, p95_ms = 0;
  int commands = ModelConfig::kChunk;  ///< commands flown per query
};

struct PolicyBench {
  std::string config_name;
  std::vector<PolicyBenchRow> rows;  ///< deployed and full, point and image
};

PolicyBench bench_policy(const Config& config, const PolicyBenchOptions& options);

/// p50 and p95 in ms of `iterations` timed calls of `query`, after `warmup` untimed ones.
std::pair<double, double> latency_ms(const std::function<void()>& query, int warmup,
                                     int iterations);

}  // namespace skytopia::policy
