#include "engine/core/error.h"
#include "policy/learner.h"

namespace skytopia::policy {

void Learner::load_encoder(const std::string&) {
  throw core::InputError("--encoder", "only the Skytopia policy has a pretrained video encoder");
}

namespace {

class SkytopiaLearner : public Learner {
 public:
  explicit SkytopiaLearner(const Config& config)
      : model_(config.model),
        goal_pose_(config.train.lambda_goal > 0),
        depth_(config.train.lambda_depth > 0) {}

  torch::nn::Module& module() override { return *model_; }
  // "goal" and "depth" only when G_χ and D_δ train, so that runs without them keep their
  // loss.csv columns.
  std::vector<std::string> terms() const override {
    std::vector<std::string> t = {"act", "fwd", "inv"};
    if (goal_pose_) t.push_back("goal");
    if (depth_) t.push_back("depth");
    return t;
  }

  std::vector<torch::Tensor> losses(const BatchTensors& batch, const TrainConfig& t) override {
    const LossTerms l = skytopia_losses(model_, batch, t);
    std::vector<torch::Tensor> out = {l.total, l.act, l.fwd, l.inv};
    if (goal_pose_) out.push_back(l.goal);
    if (depth_) out.push_back(l.depth);
    return out;
  }

  // Backbone with both query groups; action head; P_ψ and Q_ξ, and G_χ when it trains (so that
  // runs without it resume their optimizer state as before). f_φ is frozen.
  std::vector<ParamGroup> parameter_groups(const TrainConfig& t) override {
    ParamGroup backbone{model_->backbone->parameters(), t.lr_backbone};
    backbone.params.push_back(model_->prediction_queries);
    ParamGroup dynamics{model_->forward_head->parameters(), t.lr_dynamics};
    for (const torch::Tensor& p : model_->inverse_head->parameters()) dynamics.params.push_back(p);
    if (goal_pose_)
      for (const torch::Tensor& p : model_->goal_head->parameters()) dynamics.params.push_back(p);
    if (depth_)
      for (const torch::Tensor& p : model_->depth_head->parameters()) dynamics.params.push_back(p);
    return {backbone, {model_->head->parameters(), t.lr_action}, dynamics};
  }

  void save(const std::string& checkpoint, const std::string& deployed,
            const CheckpointMeta& meta) override {
    save_checkpoint(checkpoint, model_, meta);
    save_deployed(deployed, model_, meta);
  }
  void load(const std::string& checkpoint) override { load_checkpoint(checkpoint, model_); }
  void load_encoder(const std::string& path) override {
    policy::load_encoder(path, model_->encoder);
  }

 private:
  SkytopiaModel model_;
  bool goal_pose_;
  bool depth_;
};

}  // namespace

std::unique_ptr<Learner> make_skytopia_learner(const Config& config) {
  if (config.method != "skytopia")
    throw core::InternalError("make_skytopia_learner given a '" + config.method + "' config");
  return std::make_unique<SkytopiaLearner>(config);
}

}  // namespace skytopia::policy
