#include "policy/config.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"

namespace skytopia::policy {
namespace {

// Reads the optional keys of one JSON object into fields, refusing keys it was not told about.
class Section {
 public:
  Section(const nlohmann::json& j, std::string prefix, const std::string& source)
      : j_(j), prefix_(std::move(prefix)), source_(source) {
    if (!j_.is_object()) throw core::InputError(source_, "'" + name("") + "' must be an object");
  }
  ~Section() noexcept(false) {
    if (std::uncaught_exceptions() > 0) return;
    for (const auto& [key, value] : j_.items())
      if (!seen_.count(key)) throw core::InputError(source_, "unknown key '" + name(key) + "'");
  }

  void integer(const char* key, int* out, int lo, int hi) {
    const nlohmann::json* v = find(key);
    if (!v) return;
    if (!v->is_number_integer() || v->get<int64_t>() < lo || v->get<int64_t>() > hi)
      throw core::InputError(source_, "'" + name(key) + "' must be an integer in [" +
                                          std::to_string(lo) + ", " + std::to_string(hi) + "]");
    *out = v->get<int>();
  }
  void number(const char* key, double* out, double lo, double hi) {
    const nlohmann::json* v = find(key);
    if (!v) return;
    if (!v->is_number() || !std::isfinite(v->get<double>()) || v->get<double>() < lo ||
        v->get<double>() > hi)
      throw core::InputError(source_, "'" + name(key) + "' must be a number in [" +
                                          std::to_string(lo) + ", " + std::to_string(hi) + "]");
    *out = v->get<double>();
  }
  void boolean(const char* key, bool* out) {
    const nlohmann::json* v = find(key);
    if (!v) return;
    if (!v->is_boolean())
      throw core::InputError(source_, "'" + name(key) + "' must be true or false");
    *out = v->get<bool>();
  }
  void text(const char* key, std::string* out) {
    const nlohmann::json* v = find(key);
    if (!v) return;
    if (!v->is_string()) throw core::InputError(source_, "'" + name(key) + "' must be a string");
    *out = v->get<std::string>();
  }
  const nlohmann::json* find(const char* key) {
    seen_.insert(key);
    return j_.contains(key) ? &j_.at(key) : nullptr;
  }
  std::string name(const std::string& key) const {
    return prefix_.empty() ? key : key.empty() ? prefix_ : prefix_ + "." + key;
  }
  const std::string& source() const { return source_; }

 private:
  const nlohmann::json& j_;
  std::string prefix_;
  const std::string& source_;
  std::set<std::string> seen_;
};

// Section gains the three fields that are not plain numbers.
void read_head(Section& s, HeadKind* head) {
  std::string name = *head == HeadKind::kFlow ? "flow" : "regression";
  s.text("head", &name);
  if (name != "flow" && name != "regression")
    throw core::InputError(s.source(), "'model.head' must be \"flow\" or \"regression\"");
  *head = name == "flow" ? HeadKind::kFlow : HeadKind::kRegression;
}

// Writes what Section reads, with the same keys.
struct Writer {
  nlohmann::json j = nlohmann::json::object();
  void integer(const char* key, int* v, int, int) { j[key] = *v; }
  void number(const char* key, double* v, double, double) { j[key] = *v; }
  void boolean(const char* key, bool* v) { j[key] = *v; }
  void text(const char* key, std::string* v) { j[key] = *v; }
};

// Every plain field of a section, once: parse_config reads them, config_json writes them.
template <class Visitor>
void model_fields(Visitor& v, ModelConfig* m) {
  v.integer("image_size", &m->image_size, 16, 256);
  v.integer("patch", &m->patch, 2, 64);
  v.integer("width", &m->width, 16, 1024);
  v.integer("layers", &m->layers, 1, 24);
  v.integer("heads", &m->heads, 1, 16);
  v.integer("queries_per_transition", &m->queries_per_transition, 1, 64);
  v.integer("control_queries", &m->control_queries, 1, 128);
  v.boolean("pooled_goal", &m->pooled_goal);
  v.boolean("stacked_goal", &m->stacked_goal);
  v.boolean("proprioception", &m->proprioception);
  v.boolean("motion_state", &m->motion_state);
  v.boolean("head_goal", &m->head_goal);
  v.boolean("residual", &m->residual);
  v.boolean("conv_stem", &m->conv_stem);
  v.integer("encoder_patch", &m->encoder_patch, 2, 64);
  v.integer("encoder_width", &m->encoder_width, 16, 1024);
  v.integer("encoder_layers", &m->encoder_layers, 0, 24);
  v.integer("forward_layers", &m->forward_layers, 1, 24);
  v.integer("inverse_hidden", &m->inverse_hidden, 8, 4096);
  v.integer("head_width", &m->head_width, 16, 1024);
  v.integer("head_layers", &m->head_layers, 1, 24);
  v.integer("flow_steps", &m->flow_steps, 1, 100);
}

template <class Visitor>
void train_fields(Visitor& v, TrainConfig* t) {
  v.integer("steps", &t->steps, 1, 10'000'000);
  v.integer("batch", &t->batch, 1, 4096);
  v.integer("warmup", &t->warmup, 0, 10'000'000);
  v.number("lr_backbone", &t->lr_backbone, 0, 1);
  v.number("lr_action", &t->lr_action, 0, 1);
  v.number("lr_dynamics", &t->lr_dynamics, 0, 1);
  v.number("lr_min", &t->lr_min, 0, 1);
  v.number("weight_decay", &t->weight_decay, 0, 1);
  v.number("clip", &t->clip, 0, 1e6);
  v.number("lambda_fwd", &t->lambda_fwd, 0, 1e3);
  v.number("lambda_inv", &t->lambda_inv, 0, 1e3);
  v.number("lambda_goal", &t->lambda_goal, 0, 1e3);
  v.number("lambda_depth", &t->lambda_depth, 0, 1e3);
  v.number("state_dropout", &t->state_dropout, 0, 1);
  v.integer("noise_samples", &t->noise_samples, 1, 64);
  v.number("beta_alpha", &t->beta_alpha, 1e-3, 100);
  v.number("beta_beta", &t->beta_beta, 1e-3, 100);
  v.number("tau_scale", &t->tau_scale, 1e-3, 1);
  v.number("jitter", &t->jitter, 0, 1);
  v.number("augment_noise", &t->augment_noise, 0, 1);
  v.number("augment_blur", &t->augment_blur, 0, 1);
  v.number("goal_ahead_min_s", &t->goal_ahead_min_s, 0.02, 60);
  v.number("goal_ahead_max_s", &t->goal_ahead_max_s, 0.02, 60);
  v.text("goal_views", &t->goal_views);
  v.text("labels", &t->labels);
  v.text("goal_vectors", &t->goal_vectors);
  v.number("subgoal_distance", &t->subgoal_distance, 0.1, 20);
  v.number("motion_dropout", &t->motion_dropout, 0, 1);
  v.integer("checkpoint_every", &t->checkpoint_every, 1, 10'000'000);
  v.integer("threads", &t->threads, 0, 256);
}

template <class Visitor>
void baseline_fields(Visitor& v, BaselineConfig* b) {
  v.integer("cnn_width", &b->cnn_width, 4, 256);
  v.integer("mlp_hidden", &b->mlp_hidden, 8, 4096);
  v.integer("width", &b->width, 8, 1024);
  v.integer("layers", &b->layers, 1, 24);
  v.integer("heads", &b->heads, 1, 16);
  v.integer("latent", &b->latent, 1, 1024);
  v.number("kl_weight", &b->kl_weight, 0, 1e4);
  v.integer("ensemble_stride", &b->ensemble_stride, 1, ModelConfig::kChunk);
  v.number("ensemble_decay", &b->ensemble_decay, 0, 10);
  v.integer("context", &b->context, 0, 16);
  v.number("distance_weight", &b->distance_weight, 0, 1e4);
  v.integer("diffusion_steps", &b->diffusion_steps, 1, 1000);
  v.integer("unet_width", &b->unet_width, 8, 1024);
  v.integer("waypoints", &b->waypoints, 1, 32);
  v.number("waypoint_spacing_s", &b->waypoint_spacing_s, 0.02, 2);
  v.integer("plan_chunks", &b->plan_chunks, 1, 32);
  v.integer("cem_population", &b->cem_population, 2, 4096);
  v.integer("cem_elites", &b->cem_elites, 1, 4096);
  v.integer("cem_iterations", &b->cem_iterations, 1, 100);
  v.integer("memory_slots", &b->memory_slots, 1, 1024);
  v.integer("memory_top_k", &b->memory_top_k, 1, 1024);
  v.number("memory_rate", &b->memory_rate, 0, 1);
  v.number("state_kl_weight", &b->state_kl_weight, 0, 1e4);
  v.number("history_dropout", &b->history_dropout, 0, 1);
}

void parse_model(const nlohmann::json& j, const std::string& source, ModelConfig* m) {
  Section s(j, "model", source);
  model_fields(s, m);
  read_head(s, &m->head);
  auto divides = [&](int part, int whole, const char* what) {
    if (whole % part != 0)
      throw core::InputError(source, std::string("'model.") + what + "' must divide " +
                                         "model.image_size (" + std::to_string(whole) + ")");
  };
  divides(m->patch, m->image_size, "patch");
  if (m->conv_stem && (m->patch & (m->patch - 1)) != 0)
    throw core::InputError(source, "'model.patch' must be a power of two with model.conv_stem");
  divides(m->encoder_patch, m->image_size, "encoder_patch");
  if (m->width % m->heads != 0 || m->head_width % m->heads != 0 || m->encoder_width % m->heads != 0)
    throw core::InputError(source, "'model.heads' must divide width, head_width and encoder_width");
}

void parse_train(const nlohmann::json& j, const std::string& source, TrainConfig* t) {
  Section s(j, "train", source);
  train_fields(s, t);
  if (t->goal_ahead_max_s < t->goal_ahead_min_s)
    throw core::InputError(source, "'train.goal_ahead_max_s' must be at least goal_ahead_min_s");
  if (t->goal_views != "subgoal" && t->goal_views != "ahead")
    throw core::InputError(
        source, "'train.goal_views' must be \"subgoal\" or \"ahead\", got '" + t->goal_views + "'");
  if (t->labels != "expert" && t->labels != "reactive")
    throw core::InputError(
        source, "'train.labels' must be \"expert\" or \"reactive\", got '" + t->labels + "'");
  if (t->goal_vectors != "goal" && t->goal_vectors != "subgoal")
    throw core::InputError(source, "'train.goal_vectors' must be \"goal\" or \"subgoal\", got '" +
                                       t->goal_vectors + "'");
  if (const nlohmann::json* v = s.find("goal_modes")) {
    const std::string what =
        "'train.goal_modes' must be 4 non-negative numbers summing to 1 "
        "(P of (0,0), (1,0), (0,1), (1,1))";
    if (!v->is_array() || v->size() != 4) throw core::InputError(source, what);
    double sum = 0;
    for (int i = 0; i < 4; ++i) {
      if (!(*v)[i].is_number() || (*v)[i].get<double>() < 0) throw core::InputError(source, what);
      t->goal_modes[i] = (*v)[i].get<double>();
      sum += t->goal_modes[i];
    }
    if (std::abs(sum - 1) > 1e-6) throw core::InputError(source, what);
  }
  int seed = static_cast<int>(t->seed);
  s.integer("seed", &seed, 0, 2'000'000'000);
  t->seed = static_cast<uint64_t>(seed);
}

}  // namespace

Config parse_config(const nlohmann::json& j, const std::string& source) {
  Config c;
  Section s(j, "", source);
  s.text("name", &c.name);
  s.text("description", &c.description);
  if (c.name.empty()) throw core::InputError(source, "'name' must not be empty");
  s.text("method", &c.method);
  if (std::find(std::begin(kMethods), std::end(kMethods), c.method) == std::end(kMethods)) {
    std::string known;
    for (const char* m : kMethods) known += std::string(known.empty() ? "" : ", ") + m;
    throw core::InputError(source, "'method' must be one of " + known + ", got '" + c.method + "'");
  }
  if (const nlohmann::json* b = s.find("baseline")) {
    Section bs(*b, "baseline", source);
    baseline_fields(bs, &c.baseline);
    if (c.baseline.width % c.baseline.heads != 0)
      throw core::InputError(source, "'baseline.heads' must divide baseline.width");
    if (c.baseline.unet_width % 8 != 0)
      throw core::InputError(source, "'baseline.unet_width' must be a multiple of 8");
    if (c.baseline.cem_elites > c.baseline.cem_population)
      throw core::InputError(source, "'baseline.cem_elites' must not exceed cem_population");
    if (c.baseline.memory_top_k > c.baseline.memory_slots)
      throw core::InputError(source, "'baseline.memory_top_k' must not exceed memory_slots");
  }
  if (const nlohmann::json* m = s.find("model")) parse_model(*m, source, &c.model);
  if (const nlohmann::json* t = s.find("train")) parse_train(*t, source, &c.train);
  return c;
}

Config read_config(const std::string& path) {
  return parse_config(core::parse_json(core::read_text_file(path), path), path);
}

nlohmann::json config_json(const Config& c) {
  Config copy = c;  // the visitors take pointers
  Writer model, baseline, train;
  model_fields(model, &copy.model);
  baseline_fields(baseline, &copy.baseline);
  model.j["head"] = c.model.head == HeadKind::kFlow ? "flow" : "regression";
  train_fields(train, &copy.train);
  train.j["goal_modes"] = c.train.goal_modes;
  train.j["seed"] = c.train.seed;
  return {{"name", c.name},   {"description", c.description}, {"method", c.method},
          {"model", model.j}, {"baseline", baseline.j},       {"train", train.j}};
}

}  // namespace skytopia::policy
