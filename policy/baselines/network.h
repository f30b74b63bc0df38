// What every baseline network is: a module with its training losses and its inference, so one
// Learner (for policy/trainer.h) and one eval::Agent serve them all. Shapes as in BatchTensors.
//
//   std::shared_ptr<baselines::Network> net = baselines::make_network(config);
//   std::vector<torch::Tensor> l = net->losses(batch, config.train);   // total, then terms()
//   torch::Tensor chunk = net->act(observation_tensors(o, size, norm), norm, &rng);   // [1, 7, 3]
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/core/rng.h"
#include "policy/learner.h"

namespace skytopia::policy::baselines {

class Network : public torch::nn::Module {
 public:
  /// Names of the loss terms after the total.
  virtual std::vector<std::string> terms() const = 0;
  /// The total, then one value per terms(). `batch` is a training batch.
  virtual std::vector<torch::Tensor> losses(const BatchTensors& batch, const TrainConfig& t) = 0;
  /// The normalised chunk [B, 7, 3] for observations (view, goal_view, state, modes). Sampling
  /// methods draw their noise from `rng`; waypoint methods normalise their tracked commands by
  /// `n`, the checkpoint's normalizer.
  virtual torch::Tensor act(const BatchTensors& observation, const Normalizer& n,
                            core::Rng* rng) = 0;
  /// True for methods whose act() draws from its `rng` (diffusion, CEM); the others are
  /// deterministic in flight.
  virtual bool samples() const { return false; }
  /// Forgets what earlier queries of an episode left behind (context frames, ensembles).
  virtual void reset() {}
  /// How many of act()'s commands the agent executes before the next query.
  virtual int commands_per_query() const { return kN; }
  /// FLOPs of one query at `image_size`, with or without a goal view, counted as policy/flops.h
  /// counts them (products and convolutions; norms and activations are left out).
  virtual int64_t query_flops(int image_size, bool goal_view) const = 0;
  /// Parameter groups with their peak learning rates; by default all at lr_backbone.
  virtual std::vector<ParamGroup> parameter_groups(const TrainConfig& t);
};

/// N(0, I) noise of `shape` drawn from `rng`, so an agent's seed decides its samples.
torch::Tensor normal_noise(std::vector<int64_t> shape, core::Rng* rng);

/// Commands in m/s and rad/s as normalised actions [count, 3] (not clamped).
torch::Tensor unit_commands(const std::vector<physics::Command>& commands, const Normalizer& n);

/// The network of a baseline config (config.method other than "skytopia").
std::shared_ptr<Network> make_network(const Config& config);

/// A Learner over a baseline's network; its checkpoints are save_net files.
std::unique_ptr<Learner> make_network_learner(const Config& config);

}  // namespace skytopia::policy::baselines
