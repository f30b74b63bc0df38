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

torch::Tensor NavmorphNetwork::patches(const torch::Tensor& view) {
  return patches_(cnn_->feature_map(view)).flatten(2).transpose(1, 2);
}

std::pair<torch::Tensor, torch::Tensor> NavmorphNetwork::step(Memory* m,
                                                              const torch::Tensor& patches,
                                                              const torch::Tensor& chunk,
                                                              bool sample) {
  const int64_t n = patches.size(0), w = config_.width;
  m->h = gru_(torch::cat({m->z, chunk.flatten(1)}, 1), m->h);
  // Spatiotemporal fusion: the state attends over the view's patches.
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

NavmorphNetwork::Rollout NavmorphNetwork::roll_out(const std::vector<torch::Tensor>& views,
                                                   const std::vector<torch::Tensor>& chunks,
                                                   bool sample) {
  SKY_DEMAND(!views.empty() && chunks.size() + 1 == views.size());
  Rollout r{initial(views[0].size(0)), torch::zeros({views[0].size(0)}), {}};
  // The oldest view follows no chunk of this window: a zero chunk starts the recurrence.
  torch::Tensor chunk = torch::zeros({views[0].size(0), kN, kA});
  for (size_t k = 0; k < views.size(); ++k) {
    if (k > 0) chunk = chunks[k - 1];
    auto [kl, read] = step(&r.memory, views[k], chunk, sample);
    r.kl = r.kl + kl;
    r.read = read;
  }
  return r;
}

std::vector<torch::Tensor> NavmorphNetwork::losses(const BatchTensors& batch, const TrainConfig&) {
  torch::Tensor flown = batch.context_actions;
  if (is_training() && config_.history_dropout > 0 && config_.context > 0)
    flown = flown * (torch::rand({flown.size(0), 1, 1, 1}) >= config_.history_dropout);
  std::vector<torch::Tensor> views, chunks;
  for (int k = 0; k < config_.context; ++k) {
    views.push_back(patches(batch.context.select(1, k)));
    chunks.push_back(flown.select(1, k));
  }
  views.push_back(patches(batch.view));
  const Rollout r = roll_out(views, chunks, true);
  const torch::Tensor w = (waypoints(r.memory, r.read, batch) - batch.waypoints).pow(2).mean();
  const torch::Tensor kl_mean = (r.kl / static_cast<double>(views.size())).mean();
  return {w + config_.state_kl_weight * kl_mean, w, kl_mean};
}

torch::Tensor NavmorphNetwork::act(const BatchTensors& o, const Normalizer& n, core::Rng*) {
  SKY_DEMAND(o.view.size(0) == 1);
  const torch::Tensor current = patches(o.view);
  while (static_cast<int>(history_.size()) < config_.context)
    history_.emplace_back(current, torch::zeros({1, kN, kA}));
  std::vector<torch::Tensor> views, chunks;
  for (const auto& [view, chunk] : history_) {
    views.push_back(view);
    chunks.push_back(chunk);
  }
  views.push_back(current);
  const Rollout r = roll_out(views, chunks, false);
  const torch::Tensor chunk =
      tracked_chunk(waypoints(r.memory, r.read, o), config_.waypoint_spacing_s, n);
  if (config_.context > 0) {
    // What flies: chunk_commands clamps the same way.
    history_.emplace_back(current, chunk.clamp(-1, 1));
    history_.pop_front();
  }
  return chunk;
}

int64_t NavmorphNetwork::query_flops(int image_size, bool goal_view) const {
  const int64_t w = config_.width, z = config_.latent, side = ResNet18Impl::map_side(image_size),
                tokens = side * side;
  const int64_t slots = config_.memory_slots;
  // The current view's patches; the earlier views' were computed by earlier queries.
  int64_t f = cnn_->flops(image_size) + conv_flops(tokens, cnn_->features(), w, 1);
  int64_t step = linear_flops(1, z + kN * kA, 3 * w) + linear_flops(1, w, 3 * w);  // GRU gates
  step += linear_flops(1, w, w) + attention_flops(1, tokens, w);                   // fusion
  step += linear_flops(1, w, 2 * z) + linear_flops(1, 2 * w, 2 * z);      // prior, posterior
  step += 3 * linear_flops(1, w + z, w) + 2 * linear_flops(1, slots, w);  // memory
  step += attention_flops(1, config_.memory_top_k, w) / 2;                // the weighted read
  f += (config_.context + 1) * step;  // the recurrence over the window, every query
  if (goal_view) f += goal_cnn_->flops(image_size) + linear_flops(1, goal_cnn_->features(), w);
  f += linear_flops(1, kS + 2, w);
  return f + linear_flops(1, 4 * w + z, config_.mlp_hidden) +
         linear_flops(1, config_.mlp_hidden, 2 * config_.waypoints);
}

}  // namespace skytopia::policy::baselines
