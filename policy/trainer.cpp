#include "policy/trainer.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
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
  for (const char* key : {"proprioception", "motion_state", "head_goal", "residual", "flow_steps",
                          "pooled_goal", "head"})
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

// The files of a run folder.
struct RunFiles {
  explicit RunFiles(const fs::path& dir)
      : config((dir / "config.json").string()),
        checkpoint((dir / "checkpoint.pt").string()),
        optimizer((dir / "optimizer.pt").string()),
        log((dir / "loss.csv").string()),
        deployed((dir / "deployed.pt").string()) {}
  std::string config, checkpoint, optimizer, log, deployed;
};

// What a run starts from: its own checkpoint when it resumes, --init's when it fine-tunes, or
// nothing (an empty path).
struct Start {
  bool resume = false;
  std::string path;
  CheckpointMeta meta;
};

// Checks the run against what it starts from before the data loads, so a mismatch fails at once.
Start check_start(const Config& config, const TrainOptions& options,
                  const std::string& checkpoint) {
  Start s;
  s.resume = !options.fresh && fs::exists(checkpoint);
  s.path = s.resume ? checkpoint : options.init;
  if (!s.path.empty()) s.meta = read_meta(s.path);
  const Config& from = s.meta.config;
  if (s.resume && identity(from) != identity(config))
    throw core::InputError(options.out_dir, "holds a run of another config ('" + from.name +
                                                "'); pass --fresh or another --out");
  if (!options.encoder.empty() && config.method != "skytopia")
    throw core::InputError("--encoder",
                           "only the Skytopia policy has a pretrained video encoder, "
                           "not '" +
                               config.method + "'");
  if (s.resume || options.init.empty()) return s;
  if (from.method != config.method)
    throw core::InputError(options.init,
                           "is a '" + from.method + "' checkpoint, not '" + config.method + "'");
  if (!options.encoder.empty())
    throw core::InputError("--encoder", "cannot be given with --init, whose f_phi is used");
  if (weight_shapes(from.model) != weight_shapes(config.model) ||
      config_json(from)["baseline"] != config_json(config)["baseline"])
    throw core::InputError(options.init,
                           "has other model sizes than the config '" + config.name + "'");
  return s;
}

struct Split {
  std::vector<eval::FlightInfo> train, val;
};

// Every holdout_every-th flight of the folder is kept for validation.
Split split_flights(const std::string& data_dir, int holdout_every) {
  const std::vector<eval::FlightInfo> all = eval::list_flights(data_dir);
  if (all.empty()) throw core::InputError(data_dir, "holds no demonstrations");
  Split s;
  for (size_t i = 0; i < all.size(); ++i) {
    const bool hold = holdout_every > 0 && all.size() >= 2u * holdout_every &&
                      i % holdout_every == static_cast<size_t>(holdout_every - 1);
    (hold ? s.val : s.train).push_back(all[i]);
  }
  return s;
}

struct Datasets {
  std::unique_ptr<DemoDataset> train, val;  ///< val is null without held-out flights
};

Datasets load_datasets(const Config& config, const Split& split,
                       const std::function<void(const TrainProgress&)>& on_progress) {
  int loaded = 0;
  const int flights = static_cast<int>(split.train.size() + split.val.size());
  auto on_flight = [&](const eval::FlightInfo&) {
    if (on_progress) on_progress({.step = ++loaded, .steps = flights, .loading = true});
  };
  const int size = config.model.image_size;
  const ExampleExtras extras = example_extras(config);
  Datasets d;
  d.train = std::make_unique<DemoDataset>(split.train, size, on_flight, extras);
  if (!split.val.empty()) d.val = std::make_unique<DemoDataset>(split.val, size, on_flight, extras);
  return d;
}

// Where the run's weights and data came from, for the checkpoint.
nlohmann::json provenance(const Config& config, const TrainOptions& options, const Start& from,
                          const Split& split, const DemoDataset& train_set) {
  nlohmann::json p = {{"data", options.data_dir},        {"train_flights", split.train.size()},
                      {"val_flights", split.val.size()}, {"train_examples", train_set.examples()},
                      {"command", options.command},      {"method", config.method}};
  if (config.method == "skytopia")
    p["encoder"] = options.encoder.empty() ? "random, frozen" : options.encoder;
  for (const char* key : {"encoder", "init"})
    if (from.meta.provenance.contains(key)) p[key] = from.meta.provenance[key];
  if (!from.resume && !options.init.empty())
    p["init"] = {
        {"checkpoint", options.init}, {"config", from.meta.config.name}, {"step", from.meta.step}};
  return p;
}

// AdamW over the Learner's groups, one peak learning rate each, in the Learner's order.
struct Optimizer {
  std::unique_ptr<torch::optim::AdamW> adamw;
  std::vector<double> peaks;
  std::vector<torch::Tensor> trained;  ///< every parameter, for gradient clipping
};

Optimizer make_optimizer(Learner& learner, const TrainConfig& t) {
  Optimizer o;
  std::vector<torch::optim::OptimizerParamGroup> groups;
  for (ParamGroup& g : learner.parameter_groups(t)) {
    o.peaks.push_back(g.peak_lr);
    groups.emplace_back(std::move(g.params));
  }
  o.adamw = std::make_unique<torch::optim::AdamW>(std::move(groups),
                                                  torch::optim::AdamWOptions(o.peaks.at(0))
                                                      .betas({0.9, 0.95})
                                                      .eps(1e-8)
                                                      .weight_decay(t.weight_decay));
  for (auto& g : o.adamw->param_groups())
    for (const torch::Tensor& p : g.params()) o.trained.push_back(p);
  return o;
}

// loss.csv with its header; a resumed run keeps its rows up to the checkpoint.
std::ofstream open_log(const std::string& path, const std::vector<std::string>& names, bool resume,
                       int start) {
  std::string header = "kind,step,lr,loss";
  for (const std::string& n : names) header += "," + n;
  header += ",grad_norm,seconds";
  if (resume && fs::exists(path)) {
    truncate_log(path, header, start);
  } else {
    core::write_text_atomic(path, header + "\n");
  }
  return std::ofstream(path, std::ios::app);
}

std::vector<LossValue> loss_values(const std::vector<std::string>& names,
                                   const std::vector<torch::Tensor>& l) {
  std::vector<LossValue> out;
  for (size_t i = 0; i < names.size(); ++i) out.push_back({names[i], l.at(i + 1).item<double>()});
  return out;
}

// One optimisation step; its batch and noise are drawn from (seed, step), so a resumed run
// continues the same sequence.
TrainProgress train_step(Learner& learner, Optimizer& opt, const DemoDataset& data,
                         const Normalizer& norm, const TrainConfig& t, int steps, int step) {
  for (size_t g = 0; g < opt.peaks.size(); ++g)
    opt.adamw->param_groups()[g].options().set_lr(
        scheduled_lr(opt.peaks[g], t.lr_min, t.warmup, steps, step));
  core::Rng rng = core::Rng(t.seed).fork(static_cast<uint64_t>(step));
  torch::manual_seed(t.seed * 1000003ull + static_cast<uint64_t>(step));
  const BatchTensors batch = to_tensors(data.sample(t.batch, t, norm, &rng));
  learner.module().train();
  const std::vector<torch::Tensor> l = learner.losses(batch, t);
  opt.adamw->zero_grad();
  l[0].backward();
  TrainProgress p{.step = step + 1, .steps = steps, .loss = l[0].item<double>()};
  p.grad_norm = torch::nn::utils::clip_grad_norm_(opt.trained, t.clip);
  opt.adamw->step();
  p.terms = loss_values(learner.terms(), l);
  p.lr = opt.adamw->param_groups()[0].options().get_lr();
  if (!std::isfinite(p.loss))
    throw core::InternalError("training diverged at step " + std::to_string(step + 1) + " (loss " +
                              std::to_string(p.loss) + ")");
  return p;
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
  fs::create_directories(options.out_dir);
  const RunFiles files(options.out_dir);
  const Start from = check_start(config, options, files.checkpoint);
  core::write_text_atomic(files.config, config_json(config).dump(2) + "\n");

  const Split split = split_flights(options.data_dir, options.holdout_every);
  const Datasets data = load_datasets(config, split, on_progress);

  set_threads(t.threads > 0 ? t.threads : int(std::thread::hardware_concurrency()));
  torch::manual_seed(t.seed);
  const std::unique_ptr<Learner> learner = make ? make(config) : make_skytopia_learner(config);
  CheckpointMeta meta;
  meta.config = config;
  meta.normalizer = data.train->fit_normalizer(config.model.residual);
  int start = 0;
  if (!from.resume && !options.encoder.empty()) learner->load_encoder(options.encoder);
  if (!from.path.empty()) {
    learner->load(from.path);
    // Fine-tuning a non-residual run into a residual one (or back), or onto other labels, keeps
    // its weights, but its action range is the other kind's.
    if (from.resume || (from.meta.normalizer.residual == config.model.residual &&
                        from.meta.config.train.labels == config.train.labels))
      meta.normalizer = from.meta.normalizer;
    if (from.resume) start = static_cast<int>(from.meta.step);
  }
  meta.provenance = provenance(config, options, from, split, *data.train);
  meta.normalizer.proprioception = config.model.proprioception;
  meta.normalizer.motion_state = config.model.motion_state;

  Optimizer opt = make_optimizer(*learner, t);
  if (from.resume && fs::exists(files.optimizer)) torch::load(*opt.adamw, files.optimizer);
  const std::vector<std::string> names = learner->terms();
  std::ofstream log = open_log(files.log, names, from.resume, start);
  const BatchTensors val = data.val ? validation_batch(*data.val, meta.normalizer) : BatchTensors{};

  TrainSummary summary;
  summary.resumed_from = start;
  summary.train_flights = static_cast<int>(split.train.size());
  summary.val_flights = static_cast<int>(split.val.size());
  summary.train_examples = data.train->examples();
  summary.checkpoint = files.checkpoint;
  summary.deployed = files.deployed;
  auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  auto save = [&](int done) {
    meta.step = done;
    meta.provenance["val"] = nlohmann::json::object();
    for (const LossValue& v : summary.val) meta.provenance["val"][v.name] = v.value;
    learner->save(files.checkpoint, files.deployed, meta);
    torch::save(*opt.adamw, files.optimizer + ".tmp");
    fs::rename(files.optimizer + ".tmp", files.optimizer);
  };
  auto validate = [&](int done, double lr) {
    if (!data.val) return;
    torch::NoGradGuard no_grad;
    torch::manual_seed(t.seed ^ 0x7a1);  // the same τ and noise at every validation
    learner->module().eval();
    const std::vector<torch::Tensor> l = learner->losses(val, t);
    summary.val = loss_values(names, l);
    log << "val," << done << ',' << lr << ',' << l[0].item<double>();
    for (const LossValue& v : summary.val) log << ',' << v.value;
    log << ",0," << seconds() << '\n' << std::flush;
  };

  const int end = options.stop_after > 0 ? std::min(steps, start + options.stop_after) : steps;
  for (int step = start; step < end; ++step) {
    const TrainProgress p = train_step(*learner, opt, *data.train, meta.normalizer, t, steps, step);
    log << "train," << p.step << ',' << p.lr << ',' << p.loss;
    for (const LossValue& v : p.terms) log << ',' << v.value;
    log << ',' << p.grad_norm << ',' << seconds() << '\n';
    const bool last = p.step == end;
    if (p.step % options.eval_every == 0 || last) validate(p.step, p.lr);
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
