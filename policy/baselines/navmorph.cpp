#include "policy/baselines/navmorph.h"

#include "engine/core/error.h"
#include "policy/baselines/vint.h"
#include "policy/flops.h"

namespace skytopia::policy::baselines {
namespace {

namespace nn = torch::nn;

constexpr double kReadSharpness = 10;  // cosine similarities × this, then softmax over the top k

}  // namespace

NavmorphNetwork::NavmorphNetwork(const Config& config) : config_(config.baseline) {
  const BaselineConfig& b = config_;
  const int w = b.width, z = b.latent;
  cnn_ = register_module("cnn", ResNet18(b.cnn_width));
  goal_cnn_ = register_module("goal_cnn", ResNet18(b.cnn_width, 6));
  patches_ = register_module("patches", nn::Conv2d(nn::Conv2dOptions(cnn_->features(), w, 1)));
  gru_ = register_module("gru", nn::GRUCell(nn::GRUCellOptions(z + kN * kA, w)));
  fuse_query_ = register_module("fuse_query", nn::Linear(w, w));
  prior_ = register_module("prior", nn::Linear(w, 2 * z));
  posterior_ = register_module("posterior", nn::Linear(2 * w, 2 * z));
  memory_query_ = register_module("memory_query", nn::Linear(w + z, w));
  memory_key_ = register_module("memory_key", nn::Linear(w + z, w));
  memory_value_ = register_module("memory_value", nn::Linear(w + z, w));
  goal_in_ = register_module("goal_in", nn::Linear(goal_cnn_->features(), w));
  state_in_ = register_module("state_in", nn::Linear(kS + 2, w));
  head_ = register_module("head", nn::Sequential(nn::Linear(4 * w + z, b.mlp_hidden), nn::ReLU(),
                                                 nn::Linear(b.mlp_hidden, 2 * b.waypoints)));
  initial_keys_ = register_parameter("initial_keys", torch::randn({b.memory_slots, w}) * 0.5);
  initial_values_ = register_parameter("initial_values", torch::randn({b.memory_slots, w}) * 0.02);
}

NavmorphNetwork::Memory NavmorphNetwork::initial(int64_t n) const {
  const int64_t slots = config_.memory_slots, w = config_.width;
  return {torch::zeros({n, w}), torch::zeros({n, config_.latent}),
          initial_keys_.unsqueeze(0).expand({n, slots, w}),
          initial_values_.unsqueeze(0).expand({n, slots, w})};
}

std::pair<torch::Tensor, torch::Tensor> NavmorphNetwork::step(Memory* m, const torch::Tensor& view,
                                                              const torch::Tensor& chunk,
                                                              bool sample) {
  const int64_t n = view.size(0), w = config_.width;
  m->h = gru_(torch::cat({m->z, chunk.flatten(1)}, 1), m->h);
  // Spatiotemporal fusion: the state attends over the view's patches.
  const torch::Tensor patches = patches_(cnn_->feature_map(view)).flatten(2).transpose(1, 2);
  const torch::Tensor weights =
      torch::softmax(torch::bmm(patches, fuse_query_(m->h).unsqueeze(2)).squeeze(2) /
                         std::sqrt(static_cast<double>(w)),
                     1);
  const torch::Tensor e = torch::bmm(weights.unsqueeze(1), patches).squeeze(1);  // [B, w]
  const std::vector<torch::Tensor> p = prior_(m->h).chunk(2, 1);
  const std::vector<torch::Tensor> q = posterior_(torch::cat({m->h, e}, 1)).chunk(2, 1);
  m->z = sample ? q[0] + torch::exp(0.5 * q[1]) * torch::randn_like(q[0]) : q[0];
  // KL(N(μq, σq²) ‖ N(μp, σp²)) summed over dimensions.
  const torch::Tensor kl =
      0.5 * (p[1] - q[1] + (q[1].exp() + (q[0] - p[0]).pow(2)) / p[1].exp() - 1).sum(1);

  // The contextual evolution memory: read the top-k nearest keys, then write the nearest slot.
  const torch::Tensor hz = torch::cat({m->h, m->z}, 1);
  const torch::Tensor similarity =
      torch::cosine_similarity(memory_query_(hz).unsqueeze(1), m->keys, 2);  // [B, slots]
  const auto [top, index] = similarity.topk(config_.memory_top_k, 1);
  const torch::Tensor read =
      (torch::softmax(top * kReadSharpness, 1).unsqueeze(2) *
       m->values.gather(1, index.unsqueeze(2).expand({n, config_.memory_top_k, w})))
          .sum(1);
  const torch::Tensor key = memory_key_(hz), value = memory_value_(hz);
  const torch::Tensor nearest =
      torch::cosine_similarity(key.unsqueeze(1), m->keys, 2).argmax(1);  // [B]
  const torch::Tensor rate =
      torch::one_hot(nearest, config_.memory_slots).to(torch::kFloat).unsqueeze(2) *
      config_.memory_rate;
  m->keys = m->keys * (1 - rate) + rate * key.unsqueeze(1);
  m->values = m->values * (1 - rate) + rate * value.unsqueeze(1);
  return {kl, read};
}

torch::Tensor NavmorphNetwork::waypoints(const Memory& m, const torch::Tensor& read,
                                         const BatchTensors& o) {
  const int64_t n = o.view.size(0);
  torch::Tensor goal = torch::zeros({n, config_.width});
  if (o.goal_view.defined())
    goal = goal_in_(goal_cnn_(torch::cat({o.view, o.goal_view}, 1))) * o.modes.slice(1, 1, 2);
  const torch::Tensor state = state_in_(torch::cat({o.state, o.modes}, 1));
  return head_->forward(torch::cat({m.h, m.z, read, goal, state}, 1))
      .view({n, config_.waypoints, 2});
}

std::vector<torch::Tensor> NavmorphNetwork::losses(const BatchTensors& batch, const TrainConfig&) {
  const int64_t n = batch.view.size(0);
  Memory m = initial(n);
  torch::Tensor kl = torch::zeros({n});
  // The oldest context view follows no chunk of this example: a zero chunk starts the recurrence.
  torch::Tensor chunk = torch::zeros({n, kN, kA});
  const int frames = config_.context;
  for (int k = 0; k < frames; ++k) {
    kl = kl + step(&m, batch.context.select(1, k), chunk, true).first;
    chunk = batch.context_actions.select(1, k);
  }
  const auto [last_kl, read] = step(&m, batch.view, chunk, true);
  kl = (kl + last_kl) / (frames + 1);
  const torch::Tensor w = (waypoints(m, read, batch) - batch.waypoints).pow(2).mean();
  const torch::Tensor kl_mean = kl.mean();
  return {w + config_.state_kl_weight * kl_mean, w, kl_mean};
}

torch::Tensor NavmorphNetwork::act(const BatchTensors& o, const Normalizer& n, core::Rng*) {
  SKY_DEMAND(o.view.size(0) == 1);
  if (!flight_.h.defined()) {
    flight_ = initial(1);
    last_chunk_ = torch::zeros({1, kN, kA});
  }
  const torch::Tensor read = step(&flight_, o.view, last_chunk_, false).second;
  const torch::Tensor chunk =
      tracked_chunk(waypoints(flight_, read, o), config_.waypoint_spacing_s, n);
  last_chunk_ = chunk.clamp(-1, 1);  // what flies: chunk_commands clamps the same way
  return chunk;
}

int64_t NavmorphNetwork::query_flops(int image_size, bool goal_view) const {
  const int64_t w = config_.width, z = config_.latent, side = ResNet18Impl::map_side(image_size),
                tokens = side * side;
  const int64_t slots = config_.memory_slots;
  int64_t f = cnn_->flops(image_size) + conv_flops(tokens, cnn_->features(), w, 1);
  f += linear_flops(1, z + kN * kA, 3 * w) + linear_flops(1, w, 3 * w);  // GRU gates
  f += linear_flops(1, w, w) + attention_flops(1, tokens, w);            // fusion
  f += linear_flops(1, w, 2 * z) + linear_flops(1, 2 * w, 2 * z);        // prior, posterior
  f += 3 * linear_flops(1, w + z, w) + 2 * linear_flops(1, slots, w);    // memory
  f += attention_flops(1, config_.memory_top_k, w) / 2;                  // the weighted read
  if (goal_view) f += goal_cnn_->flops(image_size) + linear_flops(1, goal_cnn_->features(), w);
  f += linear_flops(1, kS + 2, w);
  return f + linear_flops(1, 4 * w + z, config_.mlp_hidden) +
         linear_flops(1, config_.mlp_hidden, 2 * config_.waypoints);
}

}  // namespace skytopia::policy::baselines
