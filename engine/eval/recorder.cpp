#include "engine/eval/recorder.h"

#include <cmath>

#include "engine/core/error.h"
#include "engine/core/rng.h"

namespace skytopia::eval {

namespace {

// Queried every control step: asks the expert for its label, then flies the label plus noise, or
// the learner's current chunk.
class Mixer : public Agent {
 public:
  Mixer(Agent& expert, Agent* learner, const RecordOptions& o)
      : expert_(expert), learner_(learner), o_(o), rng_(o.seed) {}

  std::string name() const override { return "collector"; }
  bool uses_images() const override { return learner_ && learner_->uses_images(); }
  void reset(const Episode& episode, GoalMode mode, uint64_t seed) override {
    expert_.reset(episode, GoalMode::kPoint, seed);
    if (learner_) learner_->reset(episode, mode, seed);
    noise_ = {0.f, 0.f, 0.f};
    chunk_.clear();
    next_ = 0;
  }

  std::vector<physics::Command> act(const Observation& obs) override {
    label_ = expert_.act(obs).at(0);
    if (learner_ && next_ >= chunk_.size()) {
      // A new chunk: the expert's (label by label) with probability β, else the learner's.
      expert_turn_ = rng_.chance(o_.beta);
      chunk_ = expert_turn_ ? std::vector<physics::Command>(kChunkSize) : learner_->act(obs);
      next_ = 0;
    }
    const bool expert = !learner_ || expert_turn_;
    if (learner_) ++next_;
    expert_flying_ = expert;
    return {expert ? noisy(label_) : chunk_[next_ - 1]};
  }

  const physics::Command& label() const { return label_; }
  bool expert_flying() const { return expert_flying_; }

 private:
  physics::Command noisy(const physics::Command& c) {
    if (o_.dart_sigma <= 0.f) return c;
    const float a = std::exp(-1.f / (kDemoRateHz * o_.noise_time_s));
    const float kick = o_.dart_sigma * std::sqrt(1.f - a * a);
    for (float& n : noise_) n = a * n + kick * rng_.normal();
    return {c.vx + noise_[0], c.vy + noise_[1], c.yaw_rate + noise_[2]};
  }

  Agent& expert_;
  Agent* learner_;
  const RecordOptions& o_;
  core::Rng rng_;
  std::array<float, 3> noise_{};
  std::vector<physics::Command> chunk_;
  size_t next_ = 0;
  bool expert_turn_ = true;
  bool expert_flying_ = true;
  physics::Command label_;
};

std::vector<uint8_t> subgoal_views(render::Renderer& renderer, const Episode& episode,
                                   const RecordOptions& o) {
  std::vector<uint8_t> out;
  for (const Subgoal& g : episode.subgoals) {
    const std::vector<uint8_t> v =
        render::resize_area(render_goal_view(renderer, o.runner, g.position, g.yaw), o.image_size);
    out.insert(out.end(), v.begin(), v.end());
  }
  return out;
}

}  // namespace

Flight record_flight(const scene::Scene& scene, render::Renderer& renderer, const Episode& episode,
                     Agent& expert, Agent* learner, const RecordOptions& options) {
  RunnerOptions ro = options.runner;
  ro.render_every = 1;
  ro.hold_steps = options.hold_steps;
  ro.render_depth = true;
  EpisodeRunner runner(scene, &renderer, ro);
  Mixer mixer(expert, learner, options);

  Flight flight;
  flight.episode = episode;
  flight.index = options.index;
  flight.image_size = options.image_size;
  flight.recording.round = options.round;
  flight.recording.dart_sigma = options.dart_sigma;
  flight.recording.beta = learner ? options.beta : 1.f;
  flight.recording.learner = learner ? options.learner_name : "";
  flight.recording.mode =
      std::string(goal_mode_name(learner ? options.learner_mode : GoalMode::kPoint));
  flight.recording.hold_steps = options.hold_steps;
  flight.goal_views = subgoal_views(renderer, episode, options);

  physics::State before;
  before.position = episode.start_position;
  before.orientation =
      Eigen::Quaternionf(Eigen::AngleAxisf(episode.start_yaw, Eigen::Vector3f::UnitZ()));
  size_t subgoal = 0;
  int arrived = -1;
  const auto record = [&](const StepRecord& r) {
    SKY_DEMAND(r.frame != nullptr);
    const int row_index = static_cast<int>(flight.steps.size());
    subgoal = subgoal_shown(episode, before.position, ro.subgoal_lead, subgoal);
    const StateVector state = state_vector(before, &episode.goal_position);
    std::array<float, kDemoColumns> row{};
    row[0] = static_cast<float>(row_index);
    std::copy(state.begin(), state.end(), row.begin() + 1);
    const physics::Command& label = mixer.label();
    const float values[] = {label.vx,
                            label.vy,
                            label.yaw_rate,
                            before.position.x(),
                            before.position.y(),
                            before.position.z(),
                            before.yaw(),
                            episode.goal_position.x(),
                            episode.goal_position.y(),
                            episode.goal_position.z(),
                            r.command.vx,
                            r.command.vy,
                            r.command.yaw_rate,
                            static_cast<float>(subgoal),
                            arrived >= 0 ? 1.f : 0.f,
                            mixer.expert_flying() ? 1.f : 0.f};
    std::copy(std::begin(values), std::end(values), row.begin() + 1 + kStateSize);
    flight.steps.push_back(row);
    const std::vector<uint8_t> view = render::resize_area(*r.frame, options.image_size);
    flight.frames.insert(flight.frames.end(), view.begin(), view.end());
    const std::vector<uint8_t> depth =
        render::resize_depth_decimetres(*r.frame, options.image_size);
    flight.depth.insert(flight.depth.end(), depth.begin(), depth.end());
    if (arrived < 0 && r.goal_distance <= kSuccessDistance &&
        r.state.velocity.norm() < kSuccessSpeed)
      arrived = row_index + 1;
    before = r.state;
    return true;
  };
  const GoalMode mode = learner ? options.learner_mode : GoalMode::kPoint;
  const EpisodeResult result = runner.run(episode, mixer, mode, options.seed, record);
  flight.outcome = result.outcome;
  flight.recording.arrival_step = arrived;
  return flight;
}

}  // namespace skytopia::eval
