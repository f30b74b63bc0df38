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

MonoDepthAgent::MonoDepthAgent(const std::string& depth_net, bool with_map)
    : net_(std::make_unique<Net>()) {
  net_->net = load_depth_net(depth_net);
  const size_t s = net_->net->config.image_size;
  net_->view.resize(3 * s * s);
  options_.stride = 1;  // the predicted plane is small: read every pixel
  if (with_map) {
    nav::MapOptions m;
    m.reactive = options_;
    map_.emplace(m);
  }
}

void MonoDepthAgent::reset(const eval::Episode&, eval::GoalMode, uint64_t) {
  if (map_) map_->reset();
}

MonoDepthAgent::~MonoDepthAgent() = default;

std::optional<render::Frame> MonoDepthAgent::picture() const {
  return map_ ? map_->picture() : std::nullopt;
}

render::Frame MonoDepthAgent::see(const render::Frame& view) {
  const int s = net_->net->config.image_size;
  resize_to_unit(view, s, net_->view.data());
  torch::NoGradGuard no_grad;
  const torch::Tensor unit =
      net_->net(torch::from_blob(net_->view.data(), {1, 3, s, s}, torch::kFloat)).contiguous();
  return depth_view_from_units(unit.data_ptr<float>(), s);
}

std::vector<physics::Command> MonoDepthAgent::act(const eval::Observation& obs) {
  if (obs.image == nullptr) throw core::InternalError(name() + " was given no view");
  depth_ = see(*obs.image);
  const physics::Command c =
      map_ ? map_->command(depth_, obs) : nav::reactive_command(depth_, obs, options_);
  return std::vector<physics::Command>(eval::kChunkSize, c);
}

}  // namespace skytopia::policy
