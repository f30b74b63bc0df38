#include "policy/config.h"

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
    if (!v->is_boolean()) throw core::InputError(source_, "'" + name(key) + "' must be true or false");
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

void parse_model(const nlohmann::json& j, const std::string& source, ModelConfig* m) {
  Section s(j, "model", source);
  s.integer("image_size", &m->image_size, 16, 256);
  s.integer("patch", &m->patch, 2, 64);
  s.integer("width", &m->width, 16, 1024);
  s.integer("layers", &m->layers, 1, 24);
  s.integer("heads", &m->heads, 1, 16);
  s.integer("queries_per_transition", &m->queries_per_transition, 1, 64);
  s.integer("control_queries", &m->control_queries, 1, 128);
  s.boolean("pooled_goal", &m->pooled_goal);
  s.integer("encoder_patch", &m->encoder_patch, 2, 64);
  s.integer("encoder_width", &m->encoder_width, 16, 1024);
  s.integer("encoder_layers", &m->encoder_layers, 0, 24);
  s.integer("forward_layers", &m->forward_layers, 1, 24);
  s.integer("inverse_hidden", &m->inverse_hidden, 8, 4096);
  std::string head = m->head == HeadKind::kFlow ? "flow" : "regression";
  s.text("head", &head);
  if (head != "flow" && head != "regression")
    throw core::InputError(source, "'model.head' must be \"flow\" or \"regression\"");
  m->head = head == "flow" ? HeadKind::kFlow : HeadKind::kRegression;
  s.integer("head_width", &m->head_width, 16, 1024);
  s.integer("head_layers", &m->head_layers, 1, 24);
  s.integer("flow_steps", &m->flow_steps, 1, 100);
  auto divides = [&](int part, int whole, const char* what) {
    if (whole % part != 0)
      throw core::InputError(source, std::string("'model.") + what + "' must divide " +
                                         "model.image_size (" + std::to_string(whole) + ")");
  };
  divides(m->patch, m->image_size, "patch");
  divides(m->encoder_patch, m->image_size, "encoder_patch");
  if (m->width % m->heads != 0 || m->head_width % m->heads != 0 ||
      m->encoder_width % m->heads != 0)
    throw core::InputError(source, "'model.heads' must divide width, head_width and encoder_width");
}

void parse_train(const nlohmann::json& j, const std::string& source, TrainConfig* t) {
  Section s(j, "train", source);
  s.integer("steps", &t->steps, 1, 10'000'000);
  s.integer("batch", &t->batch, 1, 4096);
  s.integer("warmup", &t->warmup, 0, 10'000'000);
  s.number("lr_backbone", &t->lr_backbone, 0, 1);
  s.number("lr_action", &t->lr_action, 0, 1);
  s.number("lr_dynamics", &t->lr_dynamics, 0, 1);
  s.number("lr_min", &t->lr_min, 0, 1);
  s.number("weight_decay", &t->weight_decay, 0, 1);
  s.number("clip", &t->clip, 0, 1e6);
  s.number("lambda_fwd", &t->lambda_fwd, 0, 1e3);
  s.number("lambda_inv", &t->lambda_inv, 0, 1e3);
  s.number("state_dropout", &t->state_dropout, 0, 1);
  s.integer("noise_samples", &t->noise_samples, 1, 64);
  s.number("beta_alpha", &t->beta_alpha, 1e-3, 100);
  s.number("beta_beta", &t->beta_beta, 1e-3, 100);
  s.number("tau_scale", &t->tau_scale, 1e-3, 1);
  s.number("jitter", &t->jitter, 0, 1);
  s.number("goal_ahead_min_s", &t->goal_ahead_min_s, 0.02, 60);
  s.number("goal_ahead_max_s", &t->goal_ahead_max_s, 0.02, 60);
  if (t->goal_ahead_max_s < t->goal_ahead_min_s)
    throw core::InputError(source, "'train.goal_ahead_max_s' must be at least goal_ahead_min_s");
  if (const nlohmann::json* v = s.find("goal_modes")) {
    const std::string what = "'train.goal_modes' must be 4 non-negative numbers summing to 1 "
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
  s.integer("checkpoint_every", &t->checkpoint_every, 1, 10'000'000);
  s.integer("threads", &t->threads, 0, 256);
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
  if (const nlohmann::json* m = s.find("model")) parse_model(*m, source, &c.model);
  if (const nlohmann::json* t = s.find("train")) parse_train(*t, source, &c.train);
  return c;
}

Config read_config(const std::string& path) {
  return parse_config(core::parse_json(core::read_text_file(path), path), path);
}

nlohmann::json config_json(const Config& c) {
  const ModelConfig& m = c.model;
  const TrainConfig& t = c.train;
  return {
      {"name", c.name},
      {"description", c.description},
      {"model",
       {{"image_size", m.image_size},
        {"patch", m.patch},
        {"width", m.width},
        {"layers", m.layers},
        {"heads", m.heads},
        {"queries_per_transition", m.queries_per_transition},
        {"control_queries", m.control_queries},
        {"pooled_goal", m.pooled_goal},
        {"encoder_patch", m.encoder_patch},
        {"encoder_width", m.encoder_width},
        {"encoder_layers", m.encoder_layers},
        {"forward_layers", m.forward_layers},
        {"inverse_hidden", m.inverse_hidden},
        {"head", m.head == HeadKind::kFlow ? "flow" : "regression"},
        {"head_width", m.head_width},
        {"head_layers", m.head_layers},
        {"flow_steps", m.flow_steps}}},
      {"train",
       {{"steps", t.steps},
        {"batch", t.batch},
        {"warmup", t.warmup},
        {"lr_backbone", t.lr_backbone},
        {"lr_action", t.lr_action},
        {"lr_dynamics", t.lr_dynamics},
        {"lr_min", t.lr_min},
        {"weight_decay", t.weight_decay},
        {"clip", t.clip},
        {"lambda_fwd", t.lambda_fwd},
        {"lambda_inv", t.lambda_inv},
        {"state_dropout", t.state_dropout},
        {"noise_samples", t.noise_samples},
        {"beta_alpha", t.beta_alpha},
        {"beta_beta", t.beta_beta},
        {"tau_scale", t.tau_scale},
        {"jitter", t.jitter},
        {"goal_modes", t.goal_modes},
        {"goal_ahead_min_s", t.goal_ahead_min_s},
        {"goal_ahead_max_s", t.goal_ahead_max_s},
        {"checkpoint_every", t.checkpoint_every},
        {"threads", t.threads},
        {"seed", t.seed}}},
  };
}

}  // namespace skytopia::policy
