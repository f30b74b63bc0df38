#include "policy/baselines/nwm.h"

#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "engine/nav/waypoint_tracker.h"
#include "policy/flops.h"

namespace skytopia::policy::baselines {
namespace {

namespace nn = torch::nn;

constexpr float kImaginedSpeed =
    2.5f;  // m/s, the demonstrations' cruise, straight at a metric goal
constexpr float kImaginedSpacing = 0.2f;
constexpr double kInitialSpread = 0.5;  // CEM's first standard deviation, normalised units

// The decoder's channels at the 1/8-size map: four times the encoder's first stage.
int decoder_channels(const BaselineConfig& b) { return 4 * b.cnn_width; }

// Nearest ×2 upsampling, a 3×3 convolution and a ReLU.
void upsample(nn::Sequential& s, int in, int out) {
  s->push_back(nn::Upsample(
      nn::UpsampleOptions().scale_factor(std::vector<double>{2, 2}).mode(torch::kNearest)));
  s->push_back(nn::Conv2d(nn::Conv2dOptions(in, out, 3).padding(1)));
  s->push_back(nn::ReLU());
}

}  // namespace

NwmNetwork::NwmNetwork(const Config& config)
    : config_(config.baseline), image_size_(config.model.image_size) {
  if (image_size_ % 8 != 0)
    throw core::InputError(config.name,
                           "NWM's decoder needs model.image_size to be a multiple "
                           "of 8, got " +
                               std::to_string(image_size_));
  const int w = config_.width, h = config_.mlp_hidden, c = decoder_channels(config_);
  const int side = image_size_ / 8;
  cnn_ = register_module("cnn", ResNet18(config_.cnn_width));
  to_latent_ = register_module("to_latent", nn::Linear(cnn_->features(), w));
  from_latent_ = register_module("from_latent", nn::Linear(w, c * side * side));
  decoder_ = register_module("decoder", nn::Sequential());
  upsample(decoder_, c, c / 2);
  upsample(decoder_, c / 2, c / 4);
  upsample(decoder_, c / 4, c / 4);
  decoder_->push_back(nn::Conv2d(nn::Conv2dOptions(c / 4, 3, 3).padding(1)));
  decoder_->push_back(nn::Sigmoid());
  predictor_ =
      register_module("predictor", nn::Sequential(nn::Linear(w + kN * kA, h), nn::ReLU(),
                                                  nn::Linear(h, h), nn::ReLU(), nn::Linear(h, w)));
}

torch::Tensor NwmNetwork::encode(const torch::Tensor& view) {
  return torch::layer_norm(to_latent_(cnn_(view)), {config_.width});
}

torch::Tensor NwmNetwork::decode(const torch::Tensor& latent) {
  const int side = image_size_ / 8;
  return decoder_->forward(from_latent_(latent).view({-1, decoder_channels(config_), side, side}));
}

torch::Tensor NwmNetwork::predict(const torch::Tensor& latent, const torch::Tensor& chunk) {
  return latent + predictor_->forward(torch::cat({latent, chunk.flatten(1)}, 1));
}

torch::Tensor NwmNetwork::roll_out(torch::Tensor latent, const torch::Tensor& chunks) {
  for (int64_t h = 0; h < chunks.size(0); ++h) latent = predict(latent, chunks[h].unsqueeze(0));
  return latent;
}

std::vector<torch::Tensor> NwmNetwork::losses(const BatchTensors& batch, const TrainConfig&) {
  const torch::Tensor latent = encode(batch.view);
  const torch::Tensor target = encode(batch.clip.select(1, kClip - 1)).detach();  // o_{t+7}
  const torch::Tensor recon = (decode(latent) - batch.view).pow(2).mean();
  const torch::Tensor predicted = (predict(latent, batch.actions) - target).pow(2).mean();
  return {recon + predicted, recon, predicted};
}

torch::Tensor NwmNetwork::plan(const torch::Tensor& latent, const torch::Tensor& goal,
                               core::Rng* rng) {
  const int64_t chunks = config_.plan_chunks, population = config_.cem_population;
  torch::Tensor mean = torch::zeros({chunks, kA});
  torch::Tensor spread = torch::full({chunks, kA}, kInitialSpread);
  for (int it = 0; it < config_.cem_iterations; ++it) {
    const torch::Tensor candidates =
        (mean + spread * normal_noise({population, chunks, kA}, rng)).clamp(-1, 1);
    torch::Tensor z = latent.expand({population, config_.width});
    for (int64_t h = 0; h < chunks; ++h)
      z = predict(z, candidates.select(1, h).unsqueeze(1).expand({population, kN, kA}));
    const torch::Tensor score = torch::cosine_similarity(z, goal.expand_as(z), 1);
    const torch::Tensor elites =
        candidates.index_select(0, std::get<1>(score.topk(config_.cem_elites)));
    mean = elites.mean(0);
    spread = config_.cem_elites > 1 ? elites.std(0) + 1e-3 : spread * 0.5;
  }
  return mean;
}

torch::Tensor NwmNetwork::act(const BatchTensors& o, const Normalizer& n, core::Rng* rng) {
  SKY_DEMAND(o.view.size(0) == 1 && rng != nullptr);
  const torch::Tensor latent = encode(o.view);
  torch::Tensor goal;
  if (o.modes[0][1].item<float>() > 0.5f) {
    goal = encode(o.goal_view);
  } else if (o.modes[0][0].item<float>() > 0.5f) {
    // The imagined goal view: fly straight at the metric goal (state dims 6, 7, heading frame).
    const Eigen::Vector2f g(o.state[0][6].item<float>() * n.state_std[6] + n.state_mean[6],
                            o.state[0][7].item<float>() * n.state_std[7] + n.state_mean[7]);
    const int steps = config_.plan_chunks * kN;
    const int count = static_cast<int>(
        std::ceil(steps / static_cast<float>(eval::kDemoRateHz) / kImaginedSpacing));
    std::vector<Eigen::Vector2f> path;
    const Eigen::Vector2f toward = g.norm() < 1e-3f ? Eigen::Vector2f::Zero() : g.normalized();
    for (int k = 1; k <= count; ++k)
      path.push_back(std::min(k * kImaginedSpacing * kImaginedSpeed, g.norm()) * toward);
    const std::vector<physics::Command> commands =
        nav::track_waypoints(path, kImaginedSpacing, steps);
    goal = roll_out(latent, unit_commands(commands, n).clamp(-1, 1).view({-1, kN, kA}));
  } else {
    goal = encode(torch::zeros_like(o.view));  // goal-free: a black goal image
  }
  return plan(latent, goal, rng)[0].view({1, 1, kA}).expand({1, kN, kA}).clone();
}

int64_t NwmNetwork::query_flops(int image_size, bool goal_view) const {
  const int64_t w = config_.width, h = config_.mlp_hidden;
  const int64_t encode = cnn_->flops(image_size) + linear_flops(1, cnn_->features(), w);
  const int64_t predict =
      linear_flops(1, w + kN * kA, h) + linear_flops(1, h, h) + linear_flops(1, h, w);
  const int64_t chunks = config_.plan_chunks;
  // The goal's latent: the goal view's encoding, or the imagined straight path's roll-out.
  const int64_t goal = goal_view ? encode : chunks * predict;
  return encode + goal +
         static_cast<int64_t>(config_.cem_iterations) * config_.cem_population * chunks * predict;
}

}  // namespace skytopia::policy::baselines
