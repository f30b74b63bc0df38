// Training examples cut from `skytopia collect`'s shards (engine/eval/demonstrations.h).
//
//   std::vector<eval::FlightInfo> flights = eval::list_flights("data/train");
//   policy::DemoDataset data(flights, /*image_size=*/64, on_loaded);  // maps the shards
//   policy::Normalizer norm = data.fit_normalizer();                   // training-set statistics
//   policy::Batch b = data.sample(32, config.train, norm, &rng);
//
// An example is any step t of a flight: the current view o_t, the clip o_t..o_{t+7} for the
// frozen encoder's targets, the chunk of labels a_t..a_{t+6}, the state s_t and a goal mode drawn
// from the config's categorical. In flights that arrived, clips and chunks that run past the last
// row repeat it, so the steps where the expert stops and holds at the goal are examples too; other
// flights (a collision, a timeout) end in motion and keep only the steps with a full clip ahead. In
// image-goal modes the goal view is the subgoal view evaluation shows at that step (or, with
// train.goal_views "ahead", the frame Δ ~ U[0.5, 4] s ahead). Views get photometric jitter, and
// with train.augment_noise and augment_blur evaluation's noise or motion blur. Frames stored at the
// model's size are read in place from the mapped shards, so a dataset larger than memory streams
// from disk; other sizes are area-resized on loading. Everything here is plain C++: the tensors are
// made in the trainer.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "engine/core/rng.h"
#include "engine/eval/demonstrations.h"
#include "engine/eval/mapped_file.h"
#include "engine/eval/perturbation.h"
#include "engine/render/frame.h"
#include "policy/config.h"

namespace skytopia::policy {

/// Actions to [-1, 1] by the training set's extrema per dimension (paper Appendix), states to zero
/// mean and unit spread. Stored in every checkpoint, so deployment converts back exactly.
/// `proprioception` is ModelConfig::proprioception, carried here so that policy_state needs
/// nothing else; a checkpoint from before the switch reads as true, which is how it was trained.
struct Normalizer {
  std::array<float, ModelConfig::kActionDims> action_min{-1, -1, -1};
  std::array<float, ModelConfig::kActionDims> action_max{1, 1, 1};
  std::array<float, ModelConfig::kStateDims> state_mean{};
  std::array<float, ModelConfig::kStateDims> state_std{1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  bool proprioception = true;
  bool motion_state = false;  ///< ModelConfig::motion_state; absent from older checkpoints
  bool residual = false;      ///< ModelConfig::residual: the action range is the residuals'

  float action_to_unit(int d, float v) const;
  float action_from_unit(int d, float u) const;
  float state_to_unit(int d, float v) const { return (v - state_mean[d]) / state_std[d]; }
};
nlohmann::json normalizer_json(const Normalizer& n);
/// Throws core::InputError naming `source` when a field is missing or a range is empty.
Normalizer parse_normalizer(const nlohmann::json& j, const std::string& source);

/// One minibatch, row-major float32. Views are RGB in [0, 1], channels first.
struct Batch {
  int size = 0;
  int image_size = 0;
  std::vector<float> view;       ///< [B][3][S][S] o_t, jittered
  std::vector<float> goal_view;  ///< [B][3][S][S] o^g, jittered (zeros where m^g = 0)
  std::vector<float> clip;       ///< [B][8][3][S][S] o_t..o_{t+7}, for f_φ (no jitter)
  std::vector<float> state;      ///< [B][13] normalised; goal dims multiplied by m^p
  std::vector<float> modes;      ///< [B][2] m^p, m^g
  std::vector<float> actions;    ///< [B][7][3] a_t..a_{t+6} in [-1, 1]
  // For the baselines (ExampleExtras):
  int context_frames = 0;
  int waypoint_count = 0;
  std::vector<float>
      context;  ///< [B][C][3][S][S] o_{t−7C}..o_{t−7}, jittered; o_0 before the start
  std::vector<float> goal_time;  ///< [B] seconds from t to the goal view (image-goal or not)
  std::vector<float> waypoints;  ///< [B][W][2] positions at t + k·spacing, heading frame at t, m
  /// [B][3] where the goal view was taken, seen from o_t: x, y in the heading frame at t (m) and
  /// the yaw turned (rad). Zeros where m^g = 0. The target of the goal-pose head G_χ.
  std::vector<float> goal_pose;
  /// [B][C][7][3] in [-1, 1]: the chunk flown into each later context view and into o_t, from
  /// t − 7C on (zero commands before the flight's start); empty unless asked for.
  std::vector<float> context_actions;
  /// [B][S][S] o_t's expected depth d as log(1 + d) / log(1 + 25.5 m), in [0, 1] (1: the sky or
  /// farther); empty unless asked for.
  std::vector<float> depth;
};

/// What examples carry beyond Skytopia's needs, for the baselines: context views one query (7
/// steps) apart, as the agent sees them in flight, and future positions for waypoint policies.
struct ExampleExtras {
  int context_frames = 0;
  int waypoints = 0;
  int waypoint_spacing = 10;      ///< steps; positions past the flight's end stay at its last row
  bool context_actions = false;   ///< for recurrent models, which step through the context
  bool goal_views_ahead = false;  ///< train.goal_views "ahead": the recorded frame Δ ahead
  bool depth = false;             ///< the depth target of o_t, for train.lambda_depth
  /// train.labels "reactive": the chunk is what the reactive depth agent commands at each row
  /// (policy/reactive_labels.h), toward the state's goal vector (the subgoal one with
  /// subgoal_distance) unless the example is goal-free.
  bool reactive_labels = false;
  /// train.goal_vectors "subgoal": the state's goal vector points this far along the flown path
  /// (policy/subgoal_vectors.h); 0 keeps the episode's goal.
  float subgoal_distance = 0.f;
};
/// The extras a config's method trains on.
ExampleExtras example_extras(const Config& config);

/// The 13-d state the policy sees: normalised, with the goal vector (dims 6..8) zeroed unless
/// `point_goal`, and velocity and attitude zeroed unless `n.proprioception`, except the motion
/// dims (0, 1, 5) when `n.motion_state` and not `drop_motion`. Training and deployment share it.
std::array<float, ModelConfig::kStateDims> policy_state(
    const Normalizer& n, std::span<const float, ModelConfig::kStateDims> raw, bool point_goal,
    bool drop_motion = false);

/// Area-average resize of an RGB8 image to size×size, channels first, in [0, 1]. `out` has
/// 3·size² floats.
void resize_to_unit(const render::Frame& frame, int size, float* out);

/// Photometric jitter in place on a [3][S][S] image: brightness, contrast and saturation factors
/// each drawn from [1 − strength, 1 + strength].
void jitter_colors(float* image, int size, float strength, core::Rng* rng);

class DemoDataset {
 public:
  /// Decodes every frame of `flights` at `image_size` (on all cores); `on_flight` is called after
  /// each flight is loaded. Throws core::InputError naming a flight whose files are broken.
  DemoDataset(const std::vector<eval::FlightInfo>& flights, int image_size,
              const std::function<void(const eval::FlightInfo&)>& on_flight = {},
              ExampleExtras extras = {});

  int flights() const { return static_cast<int>(flights_.size()); }
  /// Every step of a flight that arrived; the steps with a full clip ahead of the others.
  size_t examples() const { return examples_.size(); }
  int image_size() const { return size_; }
  const ExampleExtras& extras() const { return extras_; }

  /// Which flight and step example `index` is, and that flight's recorded rows (for probes).
  std::pair<int, int> example_at(size_t index) const {
    return {examples_[index].flight, examples_[index].step};
  }
  const eval::FlightSteps& flight_steps(int flight) const { return flights_[flight].steps; }

  /// Action extrema and state moments over every step; with `residual`, the extrema of the
  /// actions minus the goal follower's command (with and without the point goal).
  Normalizer fit_normalizer(bool residual = false) const;
  /// `batch` random examples.
  Batch sample(int batch, const TrainConfig& train, const Normalizer& norm, core::Rng* rng) const;
  /// Example `index` (0..examples()-1) with a fixed goal mode and Δ (for "ahead" goal views),
  /// without jitter or dropout: for probes and evaluation losses, which must not depend on
  /// randomness. The Δ both use: 2 s, the middle of training's U[0.5, 4].
  static constexpr int kFixedGoalAheadSteps = 100;
  void fill(size_t index, bool point_goal, bool image_goal, int goal_ahead_steps,
            const Normalizer& norm, Batch* out) const;

 private:
  struct Flight {
    eval::FlightSteps steps;
    std::shared_ptr<const eval::MappedFile> shard;  ///< holds `frames` and `goals` in place
    std::vector<uint8_t> resized;                   ///< or holds them, at another stored size
    const uint8_t* frames = nullptr;                ///< [rows][S][S][3]
    const uint8_t* goals = nullptr;                 ///< [subgoals][S][S][3]
    const uint8_t* depth = nullptr;                 ///< [rows][S][S], decimetres
    std::vector<eval::Subgoal> subgoals;
    int arrival = -1;                   ///< the row from which the drone holds at the goal, or -1
    std::vector<float> reactive;        ///< [rows][2][3] with ExampleExtras::reactive_labels
    std::vector<float> subgoals_ahead;  ///< [rows][3] with ExampleExtras::subgoal_distance
  };
  struct Example {
    int flight;
    int step;
  };
  // What one example draws: its goal inputs, Δ, and whether its motion dims are dropped.
  struct Draw {
    bool point_goal = false, image_goal = false, drop_motion = false;
    int goal_ahead_steps = 0;
    float jitter = 0.f;
    eval::Perturbation perturbation = eval::Perturbation::kNone;  ///< noise or blur, if any
    uint64_t perturbation_seed = 0;
  };
  /// The view at `hwc` as the example shows it: itself, or a perturbed copy in `scratch`.
  const uint8_t* shown(const uint8_t* hwc, const Draw& d, const float* body_velocity,
                       std::vector<uint8_t>* scratch) const;
  void append(const Example& e, const Draw& d, const Normalizer& norm, core::Rng* rng,
              Batch* out) const;
  void append_goal(const Example& e, const Draw& d, core::Rng* rng, Batch* out) const;
  void append_context(const Example& e, const Draw& d, const Normalizer& norm, core::Rng* rng,
                      Batch* out) const;
  const uint8_t* frame(const Flight& f, int step) const;
  /// Dimension `d` of the label at `row`: the recorded one, or the reactive agent's with or
  /// without the goal.
  float label(const Flight& f, int row, int d, bool goal) const;
  int subgoal_at(const Flight& f, int step) const;
  /// The raw 13-d state at `row`, its goal vector the subgoal one with subgoal_distance.
  std::array<float, kS> raw_state(const Flight& f, int row) const;
  /// The row at which the goal view of step `step` was reached (the last row at the latest).
  int goal_row(const Flight& f, int step, const Draw& d) const;
  Flight load(const eval::FlightInfo& info,
              const std::shared_ptr<const eval::MappedFile>& shard) const;

  int size_;
  ExampleExtras extras_;
  std::vector<Flight> flights_;
  std::vector<Example> examples_;
};

}  // namespace skytopia::policy
