#include "policy/mono_depth_agent.h"

#include "engine/core/error.h"
#include "policy/checkpoint.h"
#include "policy/dataset.h"
#include "policy/depth_net.h"
#include "policy/reactive_labels.h"

namespace skytopia::policy {

struct MonoDepthAgent::Net {
  DepthNet net{nullptr};
  std::vector<float> view;  ///< [3][S][S], the current view resized
};

MonoDepthAgent::MonoDepthAgent(const std::string& depth_net) : net_(std::make_unique<Net>()) {
  net_->net = load_depth_net(depth_net);
  const size_t s = net_->net->config.image_size;
  net_->view.resize(3 * s * s);
  options_.stride = 1;  // the predicted plane is small: read every pixel
}

MonoDepthAgent::~MonoDepthAgent() = default;

render::Frame MonoDepthAgent::see(const render::Frame& view) {
  const int s = net_->net->config.image_size;
  resize_to_unit(view, s, net_->view.data());
  torch::NoGradGuard no_grad;
  const torch::Tensor unit =
      net_->net(torch::from_blob(net_->view.data(), {1, 3, s, s}, torch::kFloat)).contiguous();
  return depth_view_from_units(unit.data_ptr<float>(), s);
}

std::vector<physics::Command> MonoDepthAgent::act(const eval::Observation& obs) {
  if (obs.image == nullptr) throw core::InternalError("reactive-mono was given no view");
  depth_ = see(*obs.image);
  return std::vector<physics::Command>(eval::kChunkSize,
                                       nav::reactive_command(depth_, obs, options_));
}

}  // namespace skytopia::policy
