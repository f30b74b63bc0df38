#include "policy/trainer.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"
#include "engine/eval/demonstrations.h"
#include "policy/checkpoint.h"
#include "policy/learner.h"
#include "policy/objective.h"
#include "policy/threads.h"

namespace skytopia::policy {
namespace fs = std::filesystem;
namespace {

constexpr int kValExamples = 64;

// The config as it bears on the weights: a longer or shorter run may resume the same RUN.
nlohmann::json identity(const Config& c) {
  nlohmann::json j = config_json(c);
  j["train"].erase("steps");
  j["train"].erase("checkpoint_every");
  j["train"].erase("threads");
  j.erase("description");
  return j;
}

// The model fields that shape the weights, which --init needs equal.
nlohmann::json weight_shapes(const ModelConfig& m) {
  Config c;
  c.model = m;
  nlohmann::json j = config_json(c)["model"];
  for (const char* key : {"proprioception", "motion_state", "flow_steps", "pooled_goal", "head"})
    j.erase(key);
  return j;
}

// Keeps loss.csv's header and rows up to `step`: rows a crash wrote after the last checkpoint
// would otherwise be repeated when the run resumes.
void truncate_log(const std::string& path, const std::string& header, int step) {
  std::ifstream in(path);
  std::string line, kept;
  bool first = true;
  while (std::getline(in, line)) {
    if (first) {  // the old header
      first = false;
      continue;
    }
    std::stringstream cells(line);
    std::string kind, at;
    std::getline(cells, kind, ',');
    std::getline(cells, at, ',');
    if (!at.empty() && std::stoi(at) <= step) kept += line + "\n";
  }
  core::write_text_atomic(path, header + "\n" + kept);
}

// The same examples every time, every goal mode in turn.
BatchTensors validation_batch(const DemoDataset& data, const Normalizer& norm) {
  Batch b;
  const size_t n = std::min<size_t>(kValExamples, data.examples());
  for (size_t i = 0; i < n; ++i)
    data.fill(i * data.examples() / n, i % 4 == 1 || i % 4 == 3, i % 4 >= 2,
              DemoDataset::kFixedGoalAheadSteps, norm, &b);
  return to_tensors(b);
}

}  // namespace

double TrainSummary::val_of(const std::string& name) const {
  for (const LossValue& v : val)
    if (v.name == name) return v.value;
  return 0;
}

double scheduled_lr(double peak, double floor, int warmup, int steps, int step) {
  if (step < warmup) return peak * (step + 1) / warmup;
  const double progress = steps > warmup ? double(step - warmup) / (steps - warmup) : 1.0;
  return floor + 0.5 * (peak - floor) * (1 + std::cos(M_PI * std::min(1.0, progress)));
}

TrainSummary train(const Config& config, const TrainOptions& options,
                   const std::function<void(const TrainProgress&)>& on_progress,
                   const LearnerFactory& make) {
  const auto started = std::chrono::steady_clock::now();
  const TrainConfig& t = config.train;
  const int steps = options.steps > 0 ? options.steps : t.steps;
  const fs::path out(options.out_dir);
  fs::create_directories(out);
  const std::string config_path = (out / "config.json").string();
  const std::string checkpoint = (out / "checkpoint.pt").string();
  const std::string optimizer_path = (out / "optimizer.pt").string();
  const std::string log_path = (out / "loss.csv").string();
  const bool resume = !options.fresh && fs::exists(checkpoint);
  // A resumed run continues its checkpoint; a fine-tuning run starts from --init's weights. Both
  // are checked before the data loads, so a mismatch fails at once.
  const std::string from_path = resume ? checkpoint : options.init;
  CheckpointMeta from;
  if (!from_path.empty()) from = read_meta(from_path);
  if (resume && identity(from.config) != identity(config))
    throw core::InputError(options.out_dir, "holds a run of another config ('" + from.config.name +
                                                "'); pass --fresh or another --out");
  if (!options.encoder.empty() && config.method != "skytopia")
    throw core::InputError("--encoder",
                           "only the Skytopia policy has a pretrained video encoder, "
                           "not '" +
                               config.method + "'");
  if (!resume && !options.init.empty()) {
    if (from.config.method != config.method)
      throw core::InputError(options.init, "is a '" + from.config.method + "' checkpoint, not '" +
                                               config.method + "'");
    if (!options.encoder.empty())
      throw core::InputError("--encoder", "cannot be given with --init, whose f_phi is used");
    if (weight_shapes(from.config.model) != weight_shapes(config.model) ||
        config_json(from.config)["baseline"] != config_json(config)["baseline"])
      throw core::InputError(options.init,
                             "has other model sizes than the config '" + config.name + "'");
  }
  core::write_text_atomic(config_path, config_json(config).dump(2) + "\n");

  // Data: every holdout_every-th flight is kept for validation.
  const std::vector<eval::FlightInfo> all = eval::list_flights(options.data_dir);
  if (all.empty()) throw core::InputError(options.data_dir, "holds no demonstrations");
  std::vector<eval::FlightInfo> train_flights, val_flights;
  for (size_t i = 0; i < all.size(); ++i) {
    const bool hold = options.holdout_every > 0 && all.size() >= 2u * options.holdout_every &&
                      i % options.holdout_every == static_cast<size_t>(options.holdout_every - 1);
    (hold ? val_flights : train_flights).push_back(all[i]);
  }
  int loaded = 0;
  auto on_flight = [&](const eval::FlightInfo&) {
    if (on_progress) on_progress({.step = ++loaded, .steps = int(all.size()), .loading = true});
  };
  const int size = config.model.image_size;
  const ExampleExtras extras = example_extras(config);
  const DemoDataset train_set(train_flights, size, on_flight, extras);
  std::unique_ptr<DemoDataset> val_set;
  if (!val_flights.empty())
    val_set = std::make_unique<DemoDataset>(val_flights, size, on_flight, extras);

  set_threads(t.threads > 0 ? t.threads : int(std::thread::hardware_concurrency()));
  torch::manual_seed(t.seed);
  const std::unique_ptr<Learner> learner = make ? make(config) : make_skytopia_learner(config);
  CheckpointMeta meta;
  meta.config = config;
  meta.normalizer = train_set.fit_normalizer();
  int start = 0;
  if (!resume && !options.encoder.empty()) learner->load_encoder(options.encoder);
  if (!from_path.empty()) {
    learner->load(from_path);
    meta.normalizer = from.normalizer;
    if (resume) start = static_cast<int>(from.step);
  }
  meta.provenance = {{"data", options.data_dir},          {"train_flights", train_flights.size()},
                     {"val_flights", val_flights.size()}, {"train_examples", train_set.examples()},
                     {"command", options.command},        {"method", config.method}};
  if (config.method == "skytopia")
    meta.provenance["encoder"] = options.encoder.empty() ? "random, frozen" : options.encoder;
  for (const char* key : {"encoder", "init"})
    if (from.provenance.contains(key)) meta.provenance[key] = from.provenance[key];
  if (!resume && !options.init.empty())
    meta.provenance["init"] = {
        {"checkpoint", options.init}, {"config", from.config.name}, {"step", from.step}};
  meta.normalizer.proprioception = config.model.proprioception;
  meta.normalizer.motion_state = config.model.motion_state;

  // One group per learning rate, in the Learner's order.
  std::vector<double> peaks;
  std::vector<torch::optim::OptimizerParamGroup> groups;
  for (ParamGroup& g : learner->parameter_groups(t)) {
    peaks.push_back(g.peak_lr);
    groups.emplace_back(std::move(g.params));
  }
  torch::optim::AdamW optimizer(std::move(groups), torch::optim::AdamWOptions(peaks.at(0))
                                                       .betas({0.9, 0.95})
                                                       .eps(1e-8)
                                                       .weight_decay(t.weight_decay));
  if (resume && fs::exists(optimizer_path)) torch::load(optimizer, optimizer_path);
  std::vector<torch::Tensor> trained;
  for (auto& g : optimizer.param_groups())
    for (const torch::Tensor& p : g.params()) trained.push_back(p);

  const std::vector<std::string> names = learner->terms();
  std::string header = "kind,step,lr,loss";
  for (const std::string& n : names) header += "," + n;
  header += ",grad_norm,seconds";
  if (resume && fs::exists(log_path)) {
    truncate_log(log_path, header, start);
  } else {
    core::write_text_atomic(log_path, header + "\n");
  }
  std::ofstream log(log_path, std::ios::app);
  const BatchTensors val = val_set ? validation_batch(*val_set, meta.normalizer) : BatchTensors{};

  TrainSummary summary;
  summary.resumed_from = start;
  summary.train_flights = static_cast<int>(train_flights.size());
  summary.val_flights = static_cast<int>(val_flights.size());
  summary.train_examples = train_set.examples();
  summary.checkpoint = checkpoint;
  summary.deployed = (out / "deployed.pt").string();
  auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  auto save = [&](int done) {
    meta.step = done;
    meta.provenance["val"] = nlohmann::json::object();
    for (const LossValue& v : summary.val) meta.provenance["val"][v.name] = v.value;
    learner->save(checkpoint, summary.deployed, meta);
    torch::save(optimizer, optimizer_path + ".tmp");
    fs::rename(optimizer_path + ".tmp", optimizer_path);
  };
  auto values = [&](const std::vector<torch::Tensor>& l) {
    std::vector<LossValue> out;
    for (size_t i = 0; i < names.size(); ++i) out.push_back({names[i], l.at(i + 1).item<double>()});
    return out;
  };
  auto validate = [&](int done, double lr) {
    if (!val_set) return;
    torch::NoGradGuard no_grad;
    torch::manual_seed(t.seed ^ 0x7a1);  // the same τ and noise at every validation
    learner->module().eval();
    const std::vector<torch::Tensor> l = learner->losses(val, t);
    summary.val = values(l);
    log << "val," << done << ',' << lr << ',' << l[0].item<double>();
    for (const LossValue& v : summary.val) log << ',' << v.value;
    log << ",0," << seconds() << '\n' << std::flush;
  };

  const int end = options.stop_after > 0 ? std::min(steps, start + options.stop_after) : steps;
  for (int step = start; step < end; ++step) {
    for (size_t g = 0; g < peaks.size(); ++g)
      optimizer.param_groups()[g].options().set_lr(
          scheduled_lr(peaks[g], t.lr_min, t.warmup, steps, step));
    core::Rng rng = core::Rng(t.seed).fork(static_cast<uint64_t>(step));
    torch::manual_seed(t.seed * 1000003ull + static_cast<uint64_t>(step));
    const BatchTensors batch = to_tensors(train_set.sample(t.batch, t, meta.normalizer, &rng));
    learner->module().train();
    const std::vector<torch::Tensor> l = learner->losses(batch, t);
    optimizer.zero_grad();
    l[0].backward();
    const double grad_norm = torch::nn::utils::clip_grad_norm_(trained, t.clip);
    optimizer.step();

    const double lr = optimizer.param_groups()[0].options().get_lr();
    TrainProgress p{.step = step + 1,
                    .steps = steps,
                    .loss = l[0].item<double>(),
                    .terms = values(l),
                    .lr = lr};
    if (!std::isfinite(p.loss))
      throw core::InternalError("training diverged at step " + std::to_string(step + 1) +
                                " (loss " + std::to_string(p.loss) + ")");
    log << "train," << p.step << ',' << lr << ',' << p.loss;
    for (const LossValue& v : p.terms) log << ',' << v.value;
    log << ',' << grad_norm << ',' << seconds() << '\n';
    const bool last = p.step == end;
    if (p.step % options.eval_every == 0 || last) validate(p.step, lr);
    if (p.step % t.checkpoint_every == 0 || last) {
      log << std::flush;
      save(p.step);
    }
    if (on_progress) on_progress(p);
  }
  summary.steps = std::max(start, end);
  summary.seconds = seconds();
  return summary;
}

}  // namespace skytopia::policy
