#include "policy/baselines/baselines.h"

#include "engine/core/error.h"
#include "policy/baselines/network.h"
#include "policy/checkpoint.h"
#include "policy/skytopia_agent.h"
#include "policy/threads.h"

namespace skytopia::policy::baselines {
namespace {

// A baseline's network as an eval::Agent: each query's first commands_per_query() commands run.
class NetworkAgent : public eval::Agent {
 public:
  explicit NetworkAgent(const std::string& checkpoint) : meta_(read_meta(checkpoint)) {
    net_ = make_network(meta_.config);
    load_net(checkpoint, net_.get());
    net_->eval();
  }
  std::string name() const override { return meta_.config.name; }
  bool uses_seed() const override { return net_->samples(); }
  void reset(const eval::Episode&, eval::GoalMode, uint64_t seed) override {
    rng_ = core::Rng(seed).fork(0xba5e);
    net_->reset();
  }
  std::vector<physics::Command> act(const eval::Observation& o) override {
    if (!o.image) throw core::InternalError(name() + " needs the current view");
    if (o.image_goal && !o.goal_image)
      throw core::InternalError("image-goal mode without a goal view");
    torch::InferenceMode inference;
    const BatchTensors in = observation_tensors(o, meta_.config.model.image_size, meta_.normalizer);
    return chunk_commands(net_->act(in, meta_.normalizer, &rng_), meta_.normalizer,
                          net_->commands_per_query());
  }

 private:
  CheckpointMeta meta_;
  std::shared_ptr<Network> net_;
  core::Rng rng_{0};
};

}  // namespace

PolicyBench bench_network(const Config& config, const PolicyBenchOptions& o) {
  set_threads(o.threads);
  torch::manual_seed(0);
  std::shared_ptr<Network> net = make_network(config);
  Normalizer normalizer;
  if (!o.checkpoint.empty()) {
    const CheckpointMeta meta = read_meta(o.checkpoint);
    if (meta.config.method != config.method)
      throw core::InputError(
          o.checkpoint, "holds a '" + meta.config.method + "' policy, not '" + config.method + "'");
    load_net(o.checkpoint, net.get());
    normalizer = meta.normalizer;
  }
  net->eval();
  int64_t parameters = 0;
  for (const torch::Tensor& p : net->parameters()) parameters += p.numel();

  torch::InferenceMode inference;
  const int s = config.model.image_size;
  PolicyBench out;
  out.config_name = config.name;
  for (bool image : {false, true}) {
    BatchTensors in;
    in.view = torch::rand({1, 3, s, s});
    if (image) in.goal_view = torch::rand({1, 3, s, s});
    in.state = torch::randn({1, kS});
    in.modes = torch::tensor({image ? 0.f : 1.f, image ? 1.f : 0.f}).view({1, 2});
    core::Rng rng(1);
    net->reset();
    const auto [p50, p95] =
        latency_ms([&] { net->act(in, normalizer, &rng); }, o.warmup, o.iterations);
    out.rows.push_back({config.name, image ? "image" : "point", parameters,
                        net->query_flops(s, image), p50, p95, net->commands_per_query()});
  }
  return out;
}

std::unique_ptr<Learner> make_learner(const Config& config) {
  if (config.method == "skytopia") return make_skytopia_learner(config);
  return make_network_learner(config);
}

TrainSummary train_policy(const Config& config, const TrainOptions& options,
                          const std::function<void(const TrainProgress&)>& on_progress) {
  return policy::train(config, options, on_progress, make_learner);
}

std::string checkpoint_method(const std::string& checkpoint) {
  return read_meta(checkpoint).config.method;
}

std::unique_ptr<eval::Agent> make_learned_agent(const LearnedAgentOptions& options) {
  const std::string method = checkpoint_method(options.checkpoint);
  if (!options.method.empty() && method != options.method)
    throw core::InputError(
        options.checkpoint,
        "holds a '" + method + "' policy, not one for --agent " + options.method);
  if (method == "skytopia")
    return std::make_unique<SkytopiaAgent>(
        SkytopiaAgentOptions{.checkpoint = options.checkpoint, .rtc_frozen = options.rtc_frozen});
  if (options.rtc_frozen != 0)
    throw core::InputError("--rtc",
                           "real-time chunking is for the Skytopia policy, not '" + method + "'");
  return std::make_unique<NetworkAgent>(options.checkpoint);
}

}  // namespace skytopia::policy::baselines
