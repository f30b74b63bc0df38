#include "policy/dataset.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <mutex>
#include <numbers>

#include "engine/core/error.h"
#include "engine/core/thread_pool.h"
#include "engine/render/image_io.h"

namespace skytopia::policy {
namespace {

constexpr int kStateColumn = 1;          // vx: the first of the 13 state columns of steps.f32
constexpr int kActionColumn = 14;        // a_vx
constexpr int kGoalDims[3] = {6, 7, 8};  // gx, gy, gz within the state

// Each output pixel averages the source block [floor(i·W/s), floor((i+1)·W/s)) in both axes.
std::vector<uint8_t> resize_area(const render::Frame& f, int size) {
  SKY_DEMAND(f.width >= size && f.height >= size);
  std::vector<uint8_t> out(static_cast<size_t>(size) * size * 3);
  for (int v = 0; v < size; ++v) {
    const int y0 = v * f.height / size, y1 = (v + 1) * f.height / size;
    for (int u = 0; u < size; ++u) {
      const int x0 = u * f.width / size, x1 = (u + 1) * f.width / size;
      int sum[3] = {0, 0, 0};
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
          for (int c = 0; c < 3; ++c)
            sum[c] += f.rgb[(static_cast<size_t>(y) * f.width + x) * 3 + c];
      const int n = (y1 - y0) * (x1 - x0);
      for (int c = 0; c < 3; ++c)
        out[(static_cast<size_t>(v) * size + u) * 3 + c] =
            static_cast<uint8_t>((sum[c] + n / 2) / n);
    }
  }
  return out;
}

// [S][S][3] bytes to [3][S][S] floats in [0, 1].
void to_unit(const uint8_t* hwc, int size, float* chw) {
  const size_t plane = static_cast<size_t>(size) * size;
  for (size_t p = 0; p < plane; ++p)
    for (int c = 0; c < 3; ++c) chw[c * plane + p] = hwc[p * 3 + c] / 255.f;
}

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError(path, "cannot open");
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

std::vector<uint8_t> load_view(const std::string& path, int size) {
  const std::vector<uint8_t> bytes = read_file(path);
  const render::Frame f = render::decode_image(bytes, path);
  if (f.width < size || f.height < size)
    throw core::InputError(path, "is " + std::to_string(f.width) + "x" + std::to_string(f.height) +
                                     ", smaller than the model's " + std::to_string(size) + "²");
  return resize_area(f, size);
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

// Where row `to` is seen from row `from`: x forward and y left in the heading frame at `from` (m),
// and the yaw turned between them, wrapped to (−π, π].
std::array<float, 3> heading_frame_pose(const eval::FlightSteps& steps, int from, int to) {
  const int x = eval::demo_column("x"), y = eval::demo_column("y"), yaw = eval::demo_column("yaw");
  const float heading = steps.at(from, yaw);
  const float dx = steps.at(to, x) - steps.at(from, x), dy = steps.at(to, y) - steps.at(from, y);
  const float turn = std::remainder(steps.at(to, yaw) - heading, 2 * std::numbers::pi_v<float>);
  return {std::cos(heading) * dx + std::sin(heading) * dy,
          -std::sin(heading) * dx + std::cos(heading) * dy, turn};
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
          {"proprioception", n.proprioception}};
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
                                   bool point_goal) {
  std::array<float, kS> s;
  for (int d = 0; d < kS; ++d) {
    const bool goal = d >= kGoalDims[0] && d <= kGoalDims[2];
    s[d] = (goal ? point_goal : n.proprioception) ? n.state_to_unit(d, raw[d]) : 0.f;
  }
  return s;
}

void resize_to_unit(const render::Frame& frame, int size, float* out) {
  to_unit(resize_area(frame, size).data(), size, out);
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
  const size_t frame_bytes = static_cast<size_t>(size_) * size_ * 3;
  std::mutex mutex;
  core::ThreadPool pool;
  pool.run(static_cast<int>(flights.size()), [&](int i) {
    Flight& f = flights_[i];
    f.steps = eval::read_steps(flights[i]);
    f.frames.resize(f.steps.rows * frame_bytes);
    for (int t = 0; t < f.steps.rows; ++t) {
      const std::vector<uint8_t> v = load_view(eval::frame_path(flights[i], t), size_);
      std::copy(v.begin(), v.end(), f.frames.begin() + t * frame_bytes);
    }
    f.goal = load_view(flights[i].dir + "/goal.jpg", size_);
    std::lock_guard lock(mutex);
    if (on_flight) on_flight(flights[i]);
  });
  for (int i = 0; i < static_cast<int>(flights_.size()); ++i)
    for (int t = 0; t + kClip <= flights_[i].steps.rows; ++t) examples_.push_back({i, t});
  if (examples_.empty())
    throw core::InputError(
        flights.empty() ? std::string("demonstrations") : flights[0].dir,
        "no flight has the " + std::to_string(kClip) + " steps an example needs");
}

const uint8_t* DemoDataset::frame(const Flight& f, int step) const {
  return f.frames.data() + static_cast<size_t>(step) * size_ * size_ * 3;
}

Normalizer DemoDataset::fit_normalizer() const {
  Normalizer n;
  n.action_min.fill(std::numeric_limits<float>::infinity());
  n.action_max.fill(-std::numeric_limits<float>::infinity());
  std::array<double, kS> sum{}, sum2{};
  size_t rows = 0;
  for (const Flight& f : flights_) {
    for (int t = 0; t < f.steps.rows; ++t) {
      for (int d = 0; d < kA; ++d) {
        const float a = f.steps.at(t, kActionColumn + d);
        n.action_min[d] = std::min(n.action_min[d], a);
        n.action_max[d] = std::max(n.action_max[d], a);
      }
      for (int d = 0; d < kS; ++d) {
        const double v = f.steps.at(t, kStateColumn + d);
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

void DemoDataset::append(const Example& e, bool point_goal, bool image_goal, int goal_ahead_steps,
                         const Normalizer& norm, float jitter, core::Rng* rng, Batch* out) const {
  const Flight& f = flights_[e.flight];
  const size_t image = 3 * static_cast<size_t>(size_) * size_;
  const size_t at = out->view.size();
  out->view.resize(at + image);
  to_unit(frame(f, e.step), size_, out->view.data() + at);
  if (rng) jitter_colors(out->view.data() + at, size_, jitter, rng);

  out->goal_view.resize(at + image, 0.f);
  if (image_goal) {
    const int g = e.step + goal_ahead_steps;
    to_unit(g < f.steps.rows ? frame(f, g) : f.goal.data(), size_, out->goal_view.data() + at);
    if (rng) jitter_colors(out->goal_view.data() + at, size_, jitter, rng);
  }

  for (int k = extras_.context_frames; k >= 1; --k) {
    const size_t c = out->context.size();
    out->context.resize(c + image);
    to_unit(frame(f, std::max(0, e.step - k * kN)), size_, out->context.data() + c);
    if (rng) jitter_colors(out->context.data() + c, size_, jitter, rng);
  }
  if (extras_.context_actions)
    for (int k = extras_.context_frames; k >= 1; --k)
      for (int i = 0; i < kN; ++i) {
        const int step = e.step - k * kN + i;
        for (int d = 0; d < kA; ++d)
          out->context_actions.push_back(
              step < 0 ? 0.f : norm.action_to_unit(d, f.steps.at(step, kActionColumn + d)));
      }
  const int goal_step = std::min(e.step + goal_ahead_steps, f.steps.rows - 1);
  out->goal_time.push_back(static_cast<float>(goal_step - e.step) / eval::kDemoRateHz);
  for (int k = 1; k <= extras_.waypoints; ++k) {
    const std::array<float, 3> w = heading_frame_pose(
        f.steps, e.step, std::min(e.step + k * extras_.waypoint_spacing, f.steps.rows - 1));
    out->waypoints.insert(out->waypoints.end(), w.begin(), w.begin() + 2);
  }
  const std::array<float, 3> goal_pose =
      image_goal ? heading_frame_pose(f.steps, e.step, goal_step) : std::array<float, 3>{};
  out->goal_pose.insert(out->goal_pose.end(), goal_pose.begin(), goal_pose.end());

  for (int k = 0; k < kClip; ++k) {
    const size_t c = out->clip.size();
    out->clip.resize(c + image);
    to_unit(frame(f, e.step + k), size_, out->clip.data() + c);
  }

  std::array<float, kS> raw;
  for (int d = 0; d < kS; ++d) raw[d] = f.steps.at(e.step, kStateColumn + d);
  const std::array<float, kS> s = policy_state(norm, raw, point_goal);
  out->state.insert(out->state.end(), s.begin(), s.end());
  out->modes.push_back(point_goal ? 1.f : 0.f);
  out->modes.push_back(image_goal ? 1.f : 0.f);
  for (int n = 0; n < kN; ++n)
    for (int d = 0; d < kA; ++d)
      out->actions.push_back(norm.action_to_unit(d, f.steps.at(e.step + n, kActionColumn + d)));
  out->size += 1;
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
    const int ahead = static_cast<int>(std::lround(ahead_s * eval::kDemoRateHz));
    append(e, mode == 1 || mode == 3, mode == 2 || mode == 3, ahead, norm,
           static_cast<float>(train.jitter), rng, &out);
  }
  return out;
}

void DemoDataset::fill(size_t index, bool point_goal, bool image_goal, int goal_ahead_steps,
                       const Normalizer& norm, Batch* out) const {
  SKY_DEMAND(index < examples_.size());
  out->image_size = size_;
  out->context_frames = extras_.context_frames;
  out->waypoint_count = extras_.waypoints;
  append(examples_[index], point_goal, image_goal, goal_ahead_steps, norm, 0.f, nullptr, out);
}

}  // namespace skytopia::policy
