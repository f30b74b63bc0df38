// What the training loop (policy/trainer.h) needs of a policy, so Skytopia, its ablations and
// every baseline (policy/baselines/) train through the same loop, data and checkpoints.
//
//   std::unique_ptr<policy::Learner> l = policy::make_skytopia_learner(config);
//   std::vector<torch::Tensor> loss = l->losses(batch, config.train);   // total, then terms()
//   loss[0].backward();
//   l->save("RUN/checkpoint.pt", "RUN/deployed.pt", meta);
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "policy/checkpoint.h"
#include "policy/objective.h"

namespace skytopia::policy {

/// Parameters that share one peak learning rate.
struct ParamGroup {
  std::vector<torch::Tensor> params;
  double peak_lr = 0;
};

class Learner {
 public:
  virtual ~Learner() = default;
  /// The module whose train() and eval() modes the loop sets.
  virtual torch::nn::Module& module() = 0;
  /// Names of the loss terms logged after the total (loss.csv's columns), e.g. act, fwd, inv.
  virtual std::vector<std::string> terms() const = 0;
  /// The total loss to minimise, then one value for each of terms().
  virtual std::vector<torch::Tensor> losses(const BatchTensors& batch, const TrainConfig& t) = 0;
  /// Every trained parameter, by learning rate; anything frozen is left out.
  virtual std::vector<ParamGroup> parameter_groups(const TrainConfig& t) = 0;
  /// Writes everything that resumes training, and what inference needs alone.
  virtual void save(const std::string& checkpoint, const std::string& deployed,
                    const CheckpointMeta& meta) = 0;
  /// Loads a checkpoint that save() wrote for the same config.
  virtual void load(const std::string& checkpoint) = 0;
  /// A pretrained frozen video encoder for a fresh run; only Skytopia has one.
  virtual void load_encoder(const std::string& path);
};

/// The Skytopia policy (SkytopiaModel) and its objective: terms act, fwd, inv.
std::unique_ptr<Learner> make_skytopia_learner(const Config& config);

}  // namespace skytopia::policy
