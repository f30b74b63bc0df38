// Every learned policy by its config's method: Skytopia (and its ablations) or a baseline. The
// command line trains and flies them through these two functions, so a new baseline needs only its
// network (network.h) and a line in make_network.
//
//   policy::baselines::train_policy(config, options, on_progress);   // policy::train, any method
//   std::unique_ptr<eval::Agent> a = policy::baselines::make_learned_agent("runs/bc/deployed.pt");
//
// This header is torch-free.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "engine/eval/agent.h"
#include "policy/config.h"
#include "policy/policy_bench.h"
#include "policy/trainer.h"

namespace skytopia::policy {
class Learner;
}

namespace skytopia::policy::baselines {

/// The Learner for `config.method`.
std::unique_ptr<Learner> make_learner(const Config& config);

/// policy::train with make_learner.
TrainSummary train_policy(const Config& config, const TrainOptions& options,
                          const std::function<void(const TrainProgress&)>& on_progress = {});

/// The method a checkpoint holds ("skytopia", "bc", ...). Throws core::InputError naming the
/// file when it is not a policy checkpoint.
std::string checkpoint_method(const std::string& checkpoint);

/// `skytopia bench policy` for a baseline config: parameters (every module the checkpoint holds),
/// FLOPs and latency of one query as the agent flies it, with a point goal and an image goal.
/// Each row's model is the config's name. Weights are random unless options.checkpoint is set.
PolicyBench bench_network(const Config& config, const PolicyBenchOptions& options);

struct LearnedAgentOptions {
  std::string checkpoint;  ///< full or deployed
  int rtc_frozen = 0;      ///< real-time chunking, for Skytopia only
  std::string method{};  ///< when set, the checkpoint must hold this method (an InputError if not)
};

/// An agent flying the checkpoint; its name() is the config's name. Baselines execute whole
/// chunks. Throws core::InputError naming the checkpoint when it cannot be read.
std::unique_ptr<eval::Agent> make_learned_agent(const LearnedAgentOptions& options);

}  // namespace skytopia::policy::baselines
