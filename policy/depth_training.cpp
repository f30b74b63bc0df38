#include "policy/depth_training.h"

#include <algorithm>
#include <filesystem>
#include <set>
#include <thread>

#include "engine/core/error.h"
#include "policy/checkpoint.h"
#include "policy/dataset.h"
#include "policy/depth_net.h"
#include "policy/objective.h"
#include "policy/threads.h"
#include "policy/trainer.h"

namespace skytopia::policy {
namespace {

constexpr int kDepthWarmup = 100;
constexpr int kPriorBatches = 16;  // training batches whose mean plane is the prior

struct SceneSplit {
  std::vector<eval::FlightInfo> train, val;
  std::vector<std::string> val_scenes;
};

SceneSplit split_by_scene(const std::vector<eval::FlightInfo>& flights, const std::string& data) {
  SceneSplit s;
  s.val_scenes = held_out_scenes(flights);
  if (s.val_scenes.empty())
    throw core::InputError(data, "the depth net needs flights from at least two scenes");
  for (const eval::FlightInfo& f : flights) {
    const bool held =
        std::find(s.val_scenes.begin(), s.val_scenes.end(), f.scene_id) != s.val_scenes.end();
    (held ? s.val : s.train).push_back(f);
  }
  return s;
}

// The validation windows: `windows` examples spread evenly over the held-out flights, unjittered.
struct Validation {
  torch::Tensor view, depth;
};
Validation validation_windows(const DemoDataset& val, int windows) {
  const Normalizer norm;
  Batch b;
  const size_t n = val.examples();
  const int count = static_cast<int>(std::min<size_t>(n, static_cast<size_t>(windows)));
  for (int w = 0; w < count; ++w)
    val.fill(static_cast<size_t>(w) * n / count, false, false, 0, norm, &b);
  const BatchTensors t = to_tensors(b);
  return {t.view, t.depth};
}

double validation_loss(DepthNet& net, const Validation& v) {
  torch::NoGradGuard no_grad;
  net->eval();
  double sum = 0;
  const int64_t n = v.view.size(0);
  for (int64_t i = 0; i < n; i += 64) {
    const int64_t j = std::min<int64_t>(i + 64, n);
    sum += (net(v.view.slice(0, i, j)) - v.depth.slice(0, i, j)).abs().sum().item<double>();
  }
  net->train();
  return sum / static_cast<double>(v.depth.numel());
}

}  // namespace

std::vector<std::string> held_out_scenes(const std::vector<eval::FlightInfo>& flights) {
  std::set<std::string> scenes;
  for (const eval::FlightInfo& f : flights) scenes.insert(f.scene_id);
  if (scenes.size() < 2) return {};
  std::vector<std::string> out;
  int i = 0;
  for (const std::string& s : scenes)
    if (++i % 5 == 0 || (scenes.size() < 5 && i == static_cast<int>(scenes.size())))
      out.push_back(s);
  return out;
}

DepthTrainSummary train_depth_net(const std::vector<eval::FlightInfo>& flights,
                                  const std::string& data, const DepthTrainOptions& o,
                                  const std::function<void(const DepthTrainProgress&)>& on_step) {
  if (o.image_size < 16 || o.image_size % 16 != 0)
    throw core::InputError("--image-size", "the depth net needs a multiple of 16");
  set_threads(o.threads > 0 ? o.threads : int(std::thread::hardware_concurrency()));
  torch::manual_seed(o.seed);
  const SceneSplit split = split_by_scene(flights, data);
  const ExampleExtras extras{.depth = true};
  const DemoDataset train(split.train, o.image_size, {}, extras);
  const DemoDataset val(split.val, o.image_size, {}, extras);
  if (train.examples() == 0 || val.examples() == 0)
    throw core::InputError(data, "has no examples in its training or its held-out scenes");

  DepthNet net(DepthNetConfig{.image_size = o.image_size, .width = o.width});
  DepthTrainSummary s;
  s.train_flights = train.flights();
  s.val_flights = val.flights();
  if (std::filesystem::exists(o.out)) {
    const DepthNetMeta m = read_depth_meta(o.out);
    if (m.image_size != o.image_size || m.width != o.width)
      throw core::InputError(o.out, "holds a depth net of another size; pick another --out");
    net = load_depth_net(o.out);
    s.resumed_from = m.step;
  }
  net->train();
  torch::optim::AdamW adam(net->parameters(), torch::optim::AdamWOptions(o.lr).weight_decay(1e-4));
  TrainConfig sampling;  // only the view and its depth are used
  sampling.augment_noise = o.augment_noise;
  sampling.augment_blur = o.augment_blur;
  const Normalizer norm;
  auto batch = [&](uint64_t stream) {
    core::Rng rng = core::Rng(o.seed).fork(stream);
    return to_tensors(train.sample(o.batch, sampling, norm, &rng));
  };
  torch::Tensor prior = torch::zeros({o.image_size, o.image_size});
  for (int i = 0; i < kPriorBatches; ++i)
    prior += batch(1'000'000 + i).depth.mean(0) / kPriorBatches;
  const Validation v = validation_windows(val, o.validation_windows);

  s.meta = {.image_size = o.image_size,
            .width = o.width,
            .step = s.resumed_from,
            .steps = o.steps,
            .val_scenes = split.val_scenes,
            .val_loss = 0,
            .prior_loss = (prior.unsqueeze(0) - v.depth).abs().mean().item<double>(),
            .data = data};
  std::vector<double> losses;
  for (int step = s.resumed_from; step < o.steps; ++step) {
    for (auto& group : adam.param_groups())
      group.options().set_lr(scheduled_lr(o.lr, o.lr / 100, kDepthWarmup, o.steps, step));
    const BatchTensors t = batch(static_cast<uint64_t>(step));
    const torch::Tensor loss = (net(t.view) - t.depth).abs().mean();
    adam.zero_grad();
    loss.backward();
    adam.step();
    losses.push_back(loss.item<double>());
    if (on_step) on_step({.step = step + 1, .steps = o.steps, .loss = losses.back()});
    if ((step + 1) % o.save_every == 0 || step + 1 == o.steps) {
      s.meta.step = step + 1;
      s.meta.val_loss = validation_loss(net, v);
      save_depth_net(o.out, net, s.meta);
    }
  }
  if (losses.empty()) s.meta = read_depth_meta(o.out);  // already trained this far
  const size_t tail = std::min<size_t>(20, losses.size());
  for (size_t i = losses.size() - tail; i < losses.size(); ++i) s.train_loss += losses[i] / tail;
  return s;
}

}  // namespace skytopia::policy
