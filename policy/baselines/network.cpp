#include "policy/baselines/network.h"

#include "engine/core/error.h"
#include "policy/baselines/act.h"
#include "policy/baselines/bc.h"
#include "policy/baselines/navmorph.h"
#include "policy/baselines/nomad.h"
#include "policy/baselines/nwm.h"
#include "policy/baselines/vint.h"

namespace skytopia::policy::baselines {
namespace {

class NetworkLearner : public Learner {
 public:
  explicit NetworkLearner(const Config& config) : net_(make_network(config)) {}
  torch::nn::Module& module() override { return *net_; }
  std::vector<std::string> terms() const override { return net_->terms(); }
  std::vector<torch::Tensor> losses(const BatchTensors& batch, const TrainConfig& t) override {
    return net_->losses(batch, t);
  }
  std::vector<ParamGroup> parameter_groups(const TrainConfig& t) override {
    return net_->parameter_groups(t);
  }
  void save(const std::string& checkpoint, const std::string& deployed,
            const CheckpointMeta& meta) override {
    save_net(checkpoint, *net_, meta);
    CheckpointMeta d = meta;
    d.deployed = true;
    save_net(deployed, *net_, d);
  }
  void load(const std::string& checkpoint) override { load_net(checkpoint, net_.get()); }

 private:
  std::shared_ptr<Network> net_;
};

}  // namespace

std::vector<ParamGroup> Network::parameter_groups(const TrainConfig& t) {
  return {{parameters(), t.lr_backbone}};
}

torch::Tensor normal_noise(std::vector<int64_t> shape, core::Rng* rng) {
  torch::Tensor t = torch::empty(shape);
  float* p = t.data_ptr<float>();
  for (int64_t i = 0; i < t.numel(); ++i) p[i] = rng->normal();
  return t;
}

torch::Tensor unit_commands(const std::vector<physics::Command>& commands, const Normalizer& n) {
  torch::Tensor out = torch::empty({static_cast<int64_t>(commands.size()), kA});
  float* p = out.data_ptr<float>();
  for (const physics::Command& c : commands) {
    *p++ = n.action_to_unit(0, c.vx);
    *p++ = n.action_to_unit(1, c.vy);
    *p++ = n.action_to_unit(2, c.yaw_rate);
  }
  return out;
}

std::shared_ptr<Network> make_network(const Config& config) {
  if (config.method == "bc") return std::make_shared<BcNetwork>(config);
  if (config.method == "act") return std::make_shared<ActNetwork>(config);
  if (config.method == "nomad") return std::make_shared<NomadNetwork>(config);
  if (config.method == "vint") return std::make_shared<VintNetwork>(config);
  if (config.method == "nwm") return std::make_shared<NwmNetwork>(config);
  if (config.method == "navmorph") return std::make_shared<NavmorphNetwork>(config);
  throw core::InternalError("no baseline network for method '" + config.method + "'");
}

std::unique_ptr<Learner> make_network_learner(const Config& config) {
  return std::make_unique<NetworkLearner>(config);
}

}  // namespace skytopia::policy::baselines
