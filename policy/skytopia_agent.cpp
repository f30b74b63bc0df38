#include "policy/skytopia_agent.h"

#include "engine/core/error.h"
#include "engine/core/rng.h"
#include "engine/eval/goal_follower.h"
#include "policy/dataset.h"
#include "policy/deployed.h"
#include "policy/objective.h"
#include "policy/threads.h"

namespace skytopia::policy {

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
  if (options_.threads > 0) set_threads(options_.threads);
  model_ = std::make_unique<Model>(options_.checkpoint);
}

SkytopiaAgent::~SkytopiaAgent() = default;

std::string SkytopiaAgent::name() const { return model_->policy.config().name; }

bool SkytopiaAgent::uses_seed() const {
  return model_->policy.config().model.head != HeadKind::kRegression;
}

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

  const BatchTensors in = observation_tensors(o, size, norm);
  torch::Tensor noise = torch::empty({1, kN, kA});
  for (int i = 0; i < kN * kA; ++i) noise.data_ptr<float>()[i] = model_->rng.normal();

  const torch::Tensor chunk =
      p.chunk(in.view, in.goal_view, in.state, in.modes, noise, model_->held).contiguous();
  const int keep = kN - options_.rtc_frozen;
  if (options_.rtc_frozen > 0) model_->held = chunk.slice(1, keep, kN).clone();

  std::vector<physics::Command> commands = chunk_commands(chunk, norm, keep);
  if (norm.residual) {  // the chunk is relative to the goal follower's command now
    const physics::Command base = eval::goal_follower_command(o.state[6], o.state[7], o.point_goal);
    for (physics::Command& c : commands)
      c = {c.vx + base.vx, c.vy + base.vy, c.yaw_rate + base.yaw_rate};
  }
  return commands;
}

}  // namespace skytopia::policy
