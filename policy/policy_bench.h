// `skytopia bench policy`: parameters, FLOPs per query and latency of the deployed policy against
// the full training model, for point-goal and image-goal queries.
//
//   policy::PolicyBench b = policy::bench_policy(config, {.iterations = 50, .threads = 1});
//   for (const policy::PolicyBenchRow& r : b.rows) ...
#pragma once

#include <cstdint>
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
};

struct PolicyBench {
  std::string config_name;
  std::vector<PolicyBenchRow> rows;  ///< deployed and full, point and image
};

PolicyBench bench_policy(const Config& config, const PolicyBenchOptions& options);

}  // namespace skytopia::policy
