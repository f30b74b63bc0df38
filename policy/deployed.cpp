#include "policy/deployed.h"

#include "engine/core/error.h"
#include "policy/flow_matching.h"

namespace skytopia::policy {

torch::Tensor generate_chunk(ActionHead& head, const torch::Tensor& control,
                             const torch::Tensor& state, const torch::Tensor& modes,
                             const torch::Tensor& noise, const torch::Tensor& frozen) {
  if (head->config.head == HeadKind::kRegression)
    return head->forward(torch::zeros_like(noise), torch::zeros({noise.size(0)}), control, state,
                         modes);
  const VelocityField v = [&](const torch::Tensor& x, const torch::Tensor& tau) {
    return head->forward(x, tau, control, state, modes);
  };
  return integrate_flow(v, noise, head->config.flow_steps, frozen);
}

torch::Tensor control_chunk(SkytopiaModel& model, const torch::Tensor& view,
                            const torch::Tensor& goal_view, const torch::Tensor& state,
                            const torch::Tensor& modes, const torch::Tensor& noise,
                            const torch::Tensor& frozen) {
  const BackboneOutput z =
      model->backbone(view, goal_view, state, modes, model->prediction_queries);
  return generate_chunk(model->head, z.control, state, modes, noise, frozen);
}

DeployedPolicy::DeployedPolicy(const Config& config, const Normalizer& normalizer)
    : config_(config), normalizer_(normalizer), backbone_(config.model), head_(config.model) {
  backbone_->eval();
  head_->eval();
}

DeployedPolicy DeployedPolicy::load(const std::string& path) {
  const CheckpointMeta meta = read_meta(path);
  if (meta.config.method != "skytopia")
    throw core::InputError(path,
                           "is a '" + meta.config.method + "' checkpoint, not a Skytopia one");
  DeployedPolicy p(meta.config, meta.normalizer);
  load_control_path(path, p.backbone_, p.head_);
  return p;
}

torch::Tensor DeployedPolicy::chunk(const torch::Tensor& view, const torch::Tensor& goal_view,
                                    const torch::Tensor& state, const torch::Tensor& modes,
                                    const torch::Tensor& noise, const torch::Tensor& frozen) {
  const BackboneOutput z = backbone_(view, goal_view, state, modes);
  return generate_chunk(head_, z.control, state, modes, noise, frozen);
}

}  // namespace skytopia::policy
