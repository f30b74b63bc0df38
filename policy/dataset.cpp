#include "policy/dataset.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>

#include "engine/core/error.h"
#include "engine/core/thread_pool.h"
#include "engine/eval/goal_follower.h"
#include "policy/reactive_labels.h"
#include "policy/subgoal_vectors.h"

namespace skytopia::policy {
namespace {

constexpr int kStateColumn = eval::demo_column("vx");     // the first of the 13 state columns
constexpr int kActionColumn = eval::demo_column("a_vx");  // the expert's label
constexpr int kGoalDims[3] = {6, 7, 8};                   // gx, gy, gz within the state

// [S][S][3] bytes to [3][S][S] floats in [0, 1].
void to_unit(const uint8_t* hwc, int size, float* chw) {
  const size_t plane = static_cast<size_t>(size) * size;
  for (size_t p = 0; p < plane; ++p)
    for (int c = 0; c < 3; ++c) chw[c * plane + p] = hwc[p * 3 + c] / 255.f;
}

// 0..3 from the categorical over (m^p, m^g) = (0,0), (1,0), (0,1), (1,1).
int draw_mode(const std::array<double, 4>& p, core::Rng* rng) {
  double u = rng->uniform();
  for (int i = 0; i < 3; ++i) {
    if (u < p[i]) return i;
    u -= p[i];
  }
  return 3;
}

// Where the pose (px, py, pyaw) is seen from row `from`: x forward and y left in the heading frame
// at `from` (m), and the yaw turned, wrapped to (−π, π].
std::array<float, 3> pose_seen_from(const eval::FlightSteps& steps, int from, float px, float py,
                                    float pyaw) {
  const int x = eval::demo_column("x"), y = eval::demo_column("y"), yaw = eval::demo_column("yaw");
  const float heading = steps.at(from, yaw);
  const float dx = px - steps.at(from, x), dy = py - steps.at(from, y);
  const float turn = std::remainder(pyaw - heading, 2 * std::numbers::pi_v<float>);
  return {std::cos(heading) * dx + std::sin(heading) * dy,
          -std::sin(heading) * dx + std::cos(heading) * dy, turn};
}

// Where row `to` is seen from row `from`.
std::array<float, 3> heading_frame_pose(const eval::FlightSteps& steps, int from, int to) {
  const int x = eval::demo_column("x"), y = eval::demo_column("y"), yaw = eval::demo_column("yaw");
  return pose_seen_from(steps, from, steps.at(to, x), steps.at(to, y), steps.at(to, yaw));
}

// What a chunk's labels are taken relative to at row `t`: the goal follower's command there
// with a residual normaliser (ModelConfig::residual), zero otherwise.
std::array<float, kA> action_base(const Normalizer& n, const std::array<float, kS>& raw,
                                  bool point_goal) {
  if (!n.residual) return {0.f, 0.f, 0.f};
  const physics::Command c =
      eval::goal_follower_command(raw[kGoalDims[0]], raw[kGoalDims[1]], point_goal);
  return {c.vx, c.vy, c.yaw_rate};
}

}  // namespace

float Normalizer::action_to_unit(int d, float v) const {
  return 2.f * (v - action_min[d]) / (action_max[d] - action_min[d]) - 1.f;
}
float Normalizer::action_from_unit(int d, float u) const {
  return action_min[d] + (u + 1.f) * 0.5f * (action_max[d] - action_min[d]);
}

nlohmann::json normalizer_json(const Normalizer& n) {
  return {{"action_min", n.action_min},
          {"action_max", n.action_max},
          {"state_mean", n.state_mean},
          {"state_std", n.state_std},
          {"proprioception", n.proprioception},
          {"motion_state", n.motion_state},
          {"residual", n.residual}};
}

Normalizer parse_normalizer(const nlohmann::json& j, const std::string& source) {
  Normalizer n;
  auto read = [&](const char* key, auto* out) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_array() || j[key].size() != out->size())
      throw core::InputError(source, std::string("normalizer '") + key + "' must be an array of " +
                                         std::to_string(out->size()) + " numbers");
    for (size_t i = 0; i < out->size(); ++i) {
      if (!j[key][i].is_number() || !std::isfinite(j[key][i].get<double>()))
        throw core::InputError(source, std::string("normalizer '") + key + "' must be finite");
      (*out)[i] = j[key][i].get<float>();
    }
  };
  read("action_min", &n.action_min);
  read("action_max", &n.action_max);
  read("state_mean", &n.state_mean);
  read("state_std", &n.state_std);
  if (j.contains("proprioception")) {
    if (!j["proprioception"].is_boolean())
      throw core::InputError(source, "normalizer 'proprioception' must be true or false");
    n.proprioception = j["proprioception"].get<bool>();
  }
  auto flag = [&](const char* key, bool* out) {  // absent from older checkpoints: false
    if (!j.contains(key)) return;
    if (!j[key].is_boolean())
      throw core::InputError(source, std::string("normalizer '") + key + "' must be true or false");
    *out = j[key].get<bool>();
  };
  flag("motion_state", &n.motion_state);
  flag("residual", &n.residual);
  for (int d = 0; d < kA; ++d)
    if (!(n.action_max[d] > n.action_min[d]))
      throw core::InputError(source, "normalizer action range " + std::to_string(d) + " is empty");
  for (int d = 0; d < kS; ++d)
    if (!(n.state_std[d] > 0))
      throw core::InputError(source,
                             "normalizer state_std " + std::to_string(d) + " is not positive");
  return n;
}

std::array<float, kS> policy_state(const Normalizer& n, std::span<const float, kS> raw,
                                   bool point_goal, bool drop_motion) {
  std::array<float, kS> s;
  for (int d = 0; d < kS; ++d) {
    const bool goal = d >= kGoalDims[0] && d <= kGoalDims[2];
    const bool motion = d == 0 || d == 1 || d == 5;  // vx, vy, wz
    const bool shown = goal     ? point_goal
                       : motion ? n.proprioception || (n.motion_state && !drop_motion)
                                : n.proprioception;
    s[d] = shown ? n.state_to_unit(d, raw[d]) : 0.f;
  }
  return s;
}

void resize_to_unit(const render::Frame& frame, int size, float* out) {
  to_unit(render::resize_area(frame, size).data(), size, out);
}

void jitter_colors(float* image, int size, float strength, core::Rng* rng) {
  if (strength <= 0) return;
  const float brightness = rng->uniform(1 - strength, 1 + strength);
  const float contrast = rng->uniform(1 - strength, 1 + strength);
  const float saturation = rng->uniform(1 - strength, 1 + strength);
  const size_t plane = static_cast<size_t>(size) * size;
  float* r = image;
  float* g = image + plane;
  float* b = image + 2 * plane;
  double mean = 0;
  for (size_t p = 0; p < plane; ++p) mean += 0.299f * r[p] + 0.587f * g[p] + 0.114f * b[p];
  const float grey_mean = static_cast<float>(mean / plane) * brightness;
  for (size_t p = 0; p < plane; ++p) {
    float c[3] = {r[p] * brightness, g[p] * brightness, b[p] * brightness};
    const float grey = 0.299f * c[0] + 0.587f * c[1] + 0.114f * c[2];
    for (float& v : c) {
      v = grey + (v - grey) * saturation;
      v = grey_mean + (v - grey_mean) * contrast;
      v = std::clamp(v, 0.f, 1.f);
    }
    r[p] = c[0];
    g[p] = c[1];
    b[p] = c[2];
  }
}

ExampleExtras example_extras(const Config& config) {
  ExampleExtras e;
  e.context_frames = config.baseline.context;
  e.context_actions = config.method == "navmorph";
  e.goal_views_ahead = config.train.goal_views == "ahead";
  e.depth = config.train.lambda_depth > 0;
  e.reactive_labels = config.train.labels == "reactive";
  if (config.train.goal_vectors == "subgoal")
    e.subgoal_distance = static_cast<float>(config.train.subgoal_distance);
  if (config.method == "vint" || config.method == "navmorph") {
    e.waypoints = config.baseline.waypoints;
    e.waypoint_spacing = std::max(
        1, static_cast<int>(std::lround(config.baseline.waypoint_spacing_s * eval::kDemoRateHz)));
  }
  return e;
}

DemoDataset::DemoDataset(const std::vector<eval::FlightInfo>& flights, int image_size,
                         const std::function<void(const eval::FlightInfo&)>& on_flight,
                         ExampleExtras extras)
    : size_(image_size), extras_(extras), flights_(flights.size()) {
  std::map<std::string, std::shared_ptr<const eval::MappedFile>> shards;
  for (const eval::FlightInfo& f : flights)
    if (f.image_size == size_ && !shards.count(f.shard))
      shards[f.shard] = std::make_shared<const eval::MappedFile>(f.shard);
  std::mutex mutex;
  core::ThreadPool pool;
  pool.run(static_cast<int>(flights.size()), [&](int i) {
    const auto it = shards.find(flights[i].shard);
    Flight& f = flights_[i] = load(flights[i], it == shards.end() ? nullptr : it->second);
    if (extras_.subgoal_distance > 0)
      f.subgoals_ahead = subgoal_vectors(f.steps, extras_.subgoal_distance);
    // Reactive labels steer toward the goal vector the state holds: the subgoal's, where it is.
    if (extras_.reactive_labels)
      f.reactive = reactive_labels(
          f.depth, size_,
          f.subgoals_ahead.empty() ? f.steps : with_goal_vectors(f.steps, f.subgoals_ahead));
    std::lock_guard lock(mutex);
    if (on_flight) on_flight(flights[i]);
  });
  // A flight that arrived ends holding still, so its last windows repeat a still last frame and
  // are stop examples; other flights end in motion, and keep only steps with a full clip ahead.
  for (int i = 0; i < static_cast<int>(flights_.size()); ++i) {
    const Flight& f = flights_[i];
    const int end = f.arrival >= 0 ? f.steps.rows : f.steps.rows - kClip + 1;
    for (int t = 0; t < end; ++t) examples_.push_back({i, t});
  }
  if (examples_.empty())
    throw core::InputError(
        flights.empty() ? std::string("demonstrations") : flights[0].shard,
        "holds no flight with the " + std::to_string(kClip) + " steps an example needs");
}

DemoDataset::Flight DemoDataset::load(const eval::FlightInfo& info,
                                      const std::shared_ptr<const eval::MappedFile>& shard) const {
  Flight f;
  f.steps = eval::read_steps(info);
  f.subgoals = info.episode.subgoals;
  f.arrival = info.recording.arrival_step;
  const eval::ViewArray frames = eval::locate_views(info, info.frames);
  const eval::ViewArray goals = eval::locate_views(info, info.goals);
  const eval::ViewArray depth = eval::locate_views(info, info.depth, 1);
  const std::string where = info.shard + ":" + info.key;
  if (frames.count != f.steps.rows || depth.count != f.steps.rows)
    throw core::InputError(where, "has " + std::to_string(frames.count) + " frames for " +
                                      std::to_string(f.steps.rows) + " steps");
  if (goals.count < 1 || goals.count != static_cast<int>(f.subgoals.size()))
    throw core::InputError(where, "has " + std::to_string(goals.count) + " subgoal views for " +
                                      std::to_string(f.subgoals.size()) + " subgoals");
  if (info.image_size < size_)
    throw core::InputError(where, "holds " + std::to_string(info.image_size) +
                                      "² views, smaller than the model's " + std::to_string(size_) +
                                      "²");
  if (shard) {
    f.shard = shard;
    f.frames = shard->data() + frames.offset;
    f.goals = shard->data() + goals.offset;
    f.depth = shard->data() + depth.offset;
    return f;
  }
  // Another stored size: read the arrays and shrink every view to the model's (a depth plane as
  // grey: the area average is the same on every channel).
  const auto shrink = [&](const eval::ViewArray& a, int channels, std::vector<uint8_t>* out) {
    const int s = info.image_size;
    render::Frame v = render::Frame::sized(s, s, false, false);
    const size_t plane = static_cast<size_t>(s) * s * channels;
    eval::TarMember m{info.key, a.offset, static_cast<uint64_t>(a.count) * plane};
    const std::string bytes = eval::read_member(info.shard, m);
    for (int k = 0; k < a.count; ++k) {
      for (size_t p = 0; p < v.rgb.size(); ++p)
        v.rgb[p] = static_cast<uint8_t>(bytes[k * plane + (channels == 3 ? p : p / 3)]);
      const std::vector<uint8_t> r = render::resize_area(v, size_);
      for (size_t p = 0; p < r.size(); p += 3 / channels) out->push_back(r[p]);
    }
  };
  shrink(frames, 3, &f.resized);
  const size_t goal_start = f.resized.size();
  shrink(goals, 3, &f.resized);
  const size_t depth_start = f.resized.size();
  shrink(depth, 1, &f.resized);
  f.frames = f.resized.data();
  f.goals = f.resized.data() + goal_start;
  f.depth = f.resized.data() + depth_start;
  return f;
}

float DemoDataset::label(const Flight& f, int row, int d, bool goal) const {
  if (f.reactive.empty()) return f.steps.at(row, kActionColumn + d);
  return f.reactive[(static_cast<size_t>(row) * 2 + (goal ? 0 : 1)) * kA + d];
}

const uint8_t* DemoDataset::frame(const Flight& f, int step) const {
  step = std::clamp(step, 0, f.steps.rows - 1);
  return f.frames + static_cast<size_t>(step) * size_ * size_ * 3;
}

int DemoDataset::subgoal_at(const Flight& f, int step) const {
  const int g = static_cast<int>(f.steps.at(step, eval::demo_column("subgoal")));
  return std::clamp(g, 0, static_cast<int>(f.subgoals.size()) - 1);
}

std::array<float, kS> DemoDataset::raw_state(const Flight& f, int row) const {
  std::array<float, kS> raw;
  for (int i = 0; i < kS; ++i) raw[i] = f.steps.at(row, kStateColumn + i);
  if (!f.subgoals_ahead.empty())
    for (int i = 0; i < 3; ++i)
      raw[kGoalDims[i]] = f.subgoals_ahead[static_cast<size_t>(row) * 3 + i];
  return raw;
}

int DemoDataset::goal_row(const Flight& f, int step, const Draw& d) const {
  const int last = f.steps.rows - 1;
  if (extras_.goal_views_ahead) return std::min(step + d.goal_ahead_steps, last);
  // The row where the drone's progress moved past this subgoal, or arrival for the goal itself.
  const int g = subgoal_at(f, step);
  for (int u = step + 1; u <= last; ++u)
    if (subgoal_at(f, u) > g) return u;
  return f.arrival >= step ? std::min(f.arrival, last) : last;
}

Normalizer DemoDataset::fit_normalizer(bool residual) const {
  Normalizer n;
  n.residual = residual;
  n.action_min.fill(std::numeric_limits<float>::infinity());
  n.action_max.fill(-std::numeric_limits<float>::infinity());
  std::array<double, kS> sum{}, sum2{};
  size_t rows = 0;
  for (const Flight& f : flights_) {
    for (int t = 0; t < f.steps.rows; ++t) {
      const std::array<float, kS> raw = raw_state(f, t);
      for (bool point_goal : {true, false}) {
        const std::array<float, kA> base = action_base(n, raw, point_goal);
        for (int d = 0; d < kA; ++d) {
          const float a = label(f, t, d, point_goal) - base[d];
          n.action_min[d] = std::min(n.action_min[d], a);
          n.action_max[d] = std::max(n.action_max[d], a);
        }
      }
      for (int d = 0; d < kS; ++d) {
        const double v = raw[d];
        sum[d] += v;
        sum2[d] += v * v;
      }
    }
    rows += f.steps.rows;
  }
  for (int d = 0; d < kA; ++d)  // a constant command still needs a range to divide by
    if (n.action_max[d] - n.action_min[d] < 1e-3f) {
      n.action_min[d] -= 0.5f;
      n.action_max[d] += 0.5f;
    }
  for (int d = 0; d < kS; ++d) {
    const double mean = sum[d] / rows;
    const double var = std::max(0.0, sum2[d] / rows - mean * mean);
    n.state_mean[d] = static_cast<float>(mean);
    n.state_std[d] = static_cast<float>(std::max(std::sqrt(var), 1e-3));
  }
  return n;
}

void DemoDataset::append(const Example& e, const Draw& d, const Normalizer& norm, core::Rng* rng,
                         Batch* out) const {
  const Flight& f = flights_[e.flight];
  const int last = f.steps.rows - 1;
  const size_t image = 3 * static_cast<size_t>(size_) * size_;
  const size_t at = out->view.size();
  out->view.resize(at + image);
  std::vector<uint8_t> scratch;
  const float* velocity =
      &f.steps.values[static_cast<size_t>(e.step) * eval::kDemoColumns + kStateColumn];
  to_unit(shown(frame(f, e.step), d, velocity, &scratch), size_, out->view.data() + at);
  if (rng) jitter_colors(out->view.data() + at, size_, d.jitter, rng);
  append_goal(e, d, rng, out);
  if (extras_.depth) {
    // log(1 + d) / log(1 + 25.5): metres near the drone matter more than those far away.
    const uint8_t* dm = f.depth + static_cast<size_t>(e.step) * size_ * size_;
    for (int p = 0; p < size_ * size_; ++p)
      out->depth.push_back(std::log1p(dm[p] / 10.f) / std::log1p(25.5f));
  }
  append_context(e, d, norm, rng, out);
  for (int k = 1; k <= extras_.waypoints; ++k) {
    const std::array<float, 3> w =
        heading_frame_pose(f.steps, e.step, std::min(e.step + k * extras_.waypoint_spacing, last));
    out->waypoints.insert(out->waypoints.end(), w.begin(), w.begin() + 2);
  }
  for (int k = 0; k < kClip; ++k) {
    const size_t c = out->clip.size();
    out->clip.resize(c + image);
    to_unit(frame(f, e.step + k), size_, out->clip.data() + c);
  }
  const std::array<float, kS> raw = raw_state(f, e.step);
  const std::array<float, kS> s = policy_state(norm, raw, d.point_goal, d.drop_motion);
  out->state.insert(out->state.end(), s.begin(), s.end());
  out->modes.push_back(d.point_goal ? 1.f : 0.f);
  out->modes.push_back(d.image_goal ? 1.f : 0.f);
  const std::array<float, kA> base = action_base(norm, raw, d.point_goal);
  for (int n = 0; n < kN; ++n)
    for (int i = 0; i < kA; ++i)
      out->actions.push_back(norm.action_to_unit(
          i, label(f, std::min(e.step + n, last), i, d.point_goal || d.image_goal) - base[i]));
  out->size += 1;
}

const uint8_t* DemoDataset::shown(const uint8_t* hwc, const Draw& d, const float* body_velocity,
                                  std::vector<uint8_t>* scratch) const {
  if (d.perturbation == eval::Perturbation::kNone) return hwc;
  render::Frame f = render::Frame::sized(size_, size_, false, false);
  std::copy_n(hwc, f.rgb.size(), f.rgb.data());
  // Evaluation perturbs the 256² render; at S² the blur is as long relative to the image, and at
  // least 2 px, or a 64² view would not blur at rest.
  eval::PerturbationStrength strength;
  strength.blur_pixels_per_mps *= size_ / 256.f;
  strength.blur_min_pixels =
      std::max(2, static_cast<int>(std::lround(strength.blur_min_pixels * size_ / 256.f)));
  eval::Perturber(d.perturbation, d.perturbation_seed, strength)
      .apply(&f, Eigen::Vector3f(body_velocity[0], body_velocity[1], body_velocity[2]));
  *scratch = std::move(f.rgb);
  return scratch->data();
}

void DemoDataset::append_goal(const Example& e, const Draw& d, core::Rng* rng, Batch* out) const {
  const Flight& f = flights_[e.flight];
  const size_t image = 3 * static_cast<size_t>(size_) * size_;
  const size_t at = out->goal_view.size();
  out->goal_view.resize(at + image, 0.f);
  const int reached = goal_row(f, e.step, d);
  out->goal_time.push_back(static_cast<float>(reached - e.step) / eval::kDemoRateHz);
  std::array<float, 3> pose{};
  if (d.image_goal) {
    const uint8_t* view = nullptr;
    const auto subgoal_view = [&](int g) {
      return f.goals + static_cast<size_t>(g) * size_ * size_ * 3;
    };
    if (extras_.goal_views_ahead) {
      const int g = e.step + d.goal_ahead_steps;
      view = g < f.steps.rows ? frame(f, g) : subgoal_view(static_cast<int>(f.subgoals.size()) - 1);
      pose = heading_frame_pose(f.steps, e.step, reached);
    } else {
      const eval::Subgoal& g = f.subgoals[static_cast<size_t>(subgoal_at(f, e.step))];
      view = subgoal_view(subgoal_at(f, e.step));
      pose = pose_seen_from(f.steps, e.step, g.position.x(), g.position.y(), g.yaw);
    }
    std::vector<uint8_t> scratch;
    const float at_rest[3] = {0.f, 0.f, 0.f};  // goal views are rendered still
    to_unit(shown(view, d, at_rest, &scratch), size_, out->goal_view.data() + at);
    if (rng) jitter_colors(out->goal_view.data() + at, size_, d.jitter, rng);
  }
  out->goal_pose.insert(out->goal_pose.end(), pose.begin(), pose.end());
}

void DemoDataset::append_context(const Example& e, const Draw& d, const Normalizer& norm,
                                 core::Rng* rng, Batch* out) const {
  const Flight& f = flights_[e.flight];
  const size_t image = 3 * static_cast<size_t>(size_) * size_;
  for (int k = extras_.context_frames; k >= 1; --k) {
    const size_t c = out->context.size();
    out->context.resize(c + image);
    to_unit(frame(f, std::max(0, e.step - k * kN)), size_, out->context.data() + c);
    if (rng) jitter_colors(out->context.data() + c, size_, d.jitter, rng);
  }
  if (!extras_.context_actions) return;
  for (int k = extras_.context_frames; k >= 1; --k)
    for (int i = 0; i < kN; ++i) {
      const int step = e.step - k * kN + i;
      for (int a = 0; a < kA; ++a)
        out->context_actions.push_back(
            step < 0 ? 0.f : norm.action_to_unit(a, f.steps.at(step, kActionColumn + a)));
    }
}

Batch DemoDataset::sample(int batch, const TrainConfig& train, const Normalizer& norm,
                          core::Rng* rng) const {
  Batch out;
  out.image_size = size_;
  out.context_frames = extras_.context_frames;
  out.waypoint_count = extras_.waypoints;
  for (int b = 0; b < batch; ++b) {
    const Example& e = examples_[rng->integer(0, static_cast<int>(examples_.size()) - 1)];
    const int mode = draw_mode(train.goal_modes, rng);
    const double ahead_s = rng->uniform(static_cast<float>(train.goal_ahead_min_s),
                                        static_cast<float>(train.goal_ahead_max_s));
    Draw d;
    d.point_goal = mode == 1 || mode == 3;
    d.image_goal = mode == 2 || mode == 3;
    d.goal_ahead_steps = static_cast<int>(std::lround(ahead_s * eval::kDemoRateHz));
    d.drop_motion = norm.motion_state && rng->chance(train.motion_dropout);
    d.jitter = static_cast<float>(train.jitter);
    // Drawn only when asked for, so that runs without augmentation keep their batches.
    if (train.augment_noise > 0 && rng->chance(train.augment_noise))
      d.perturbation = eval::Perturbation::kNoise;
    else if (train.augment_blur > 0 && rng->chance(train.augment_blur))
      d.perturbation = eval::Perturbation::kBlur;
    if (d.perturbation != eval::Perturbation::kNone) d.perturbation_seed = rng->next();
    append(e, d, norm, rng, &out);
  }
  return out;
}

void DemoDataset::fill(size_t index, bool point_goal, bool image_goal, int goal_ahead_steps,
                       const Normalizer& norm, Batch* out) const {
  SKY_DEMAND(index < examples_.size());
  out->image_size = size_;
  out->context_frames = extras_.context_frames;
  out->waypoint_count = extras_.waypoints;
  Draw d;
  d.point_goal = point_goal;
  d.image_goal = image_goal;
  d.goal_ahead_steps = goal_ahead_steps;
  append(examples_[index], d, norm, nullptr, out);
}

}  // namespace skytopia::policy
