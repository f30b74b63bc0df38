#include "policy/skytopia_agent.h"

#include "engine/core/error.h"
#include "engine/core/rng.h"
#include "policy/dataset.h"
#include "policy/deployed.h"

namespace skytopia::policy {
namespace {

torch::Tensor view_tensor(const render::Frame& frame, int size) {
  torch::Tensor t = torch::empty({1, 3, size, size});
  resize_to_unit(frame, size, t.data_ptr<float>());
  return t;
}

}  // namespace

struct SkytopiaAgent::Model {
  explicit Model(const std::string& path) : policy(DeployedPolicy::load(path)) {}
  DeployedPolicy policy;
  core::Rng rng{0};
  torch::Tensor held;  ///< [1, F, 3] commands held back for the next chunk (real-time chunking)
};

SkytopiaAgent::SkytopiaAgent(SkytopiaAgentOptions options) : options_(std::move(options)) {
  if (options_.rtc_frozen < 0 || options_.rtc_frozen > kN / 2)
    throw core::InputError("--rtc", "frozen commands must be in [0, " + std::to_string(kN / 2) +
                                        "], got " + std::to_string(options_.rtc_frozen));
  if (options_.threads > 0) torch::set_num_threads(options_.threads);
  model_ = std::make_unique<Model>(options_.checkpoint);
}

SkytopiaAgent::~SkytopiaAgent() = default;

std::string SkytopiaAgent::name() const { return model_->policy.config().name; }

void SkytopiaAgent::reset(const eval::Episode&, eval::GoalMode, uint64_t seed) {
  model_->rng = core::Rng(seed).fork(0x5c7);
  model_->held = torch::Tensor();
}

std::vector<physics::Command> SkytopiaAgent::act(const eval::Observation& o) {
  if (!o.image) throw core::InternalError("SkytopiaAgent needs the current view");
  if (o.image_goal && !o.goal_image)
    throw core::InternalError("image-goal mode without a goal view");
  torch::InferenceMode inference;
  DeployedPolicy& p = model_->policy;
  const int size = p.config().model.image_size;
  const Normalizer& norm = p.normalizer();

  const torch::Tensor view = view_tensor(*o.image, size);
  const torch::Tensor goal = o.image_goal ? view_tensor(*o.goal_image, size) : torch::Tensor();
  const std::array<float, ModelConfig::kStateDims> s = policy_state(norm, o.state, o.point_goal);
  const torch::Tensor state =
      torch::from_blob(const_cast<float*>(s.data()), {1, ModelConfig::kStateDims}).clone();
  const torch::Tensor modes =
      torch::tensor({o.point_goal ? 1.f : 0.f, o.image_goal ? 1.f : 0.f}).view({1, 2});
  torch::Tensor noise = torch::empty({1, kN, kA});
  for (int i = 0; i < kN * kA; ++i) noise.data_ptr<float>()[i] = model_->rng.normal();

  const torch::Tensor chunk = p.chunk(view, goal, state, modes, noise, model_->held).contiguous();
  const int keep = kN - options_.rtc_frozen;
  if (options_.rtc_frozen > 0) model_->held = chunk.slice(1, keep, kN).clone();

  std::vector<physics::Command> out;
  const float* a = chunk.data_ptr<float>();
  for (int n = 0; n < keep; ++n) {
    const float* c = a + n * kA;
    out.push_back({norm.action_from_unit(0, std::clamp(c[0], -1.f, 1.f)),
                   norm.action_from_unit(1, std::clamp(c[1], -1.f, 1.f)),
                   norm.action_from_unit(2, std::clamp(c[2], -1.f, 1.f))});
  }
  return out;
}

}  // namespace skytopia::policy
