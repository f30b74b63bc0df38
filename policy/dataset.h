// Training examples cut from `skytopia collect`'s demonstrations (engine/eval/demonstrations.h).
//
//   std::vector<eval::FlightInfo> flights = eval::list_flights("data/train");
//   policy::DemoDataset data(flights, /*image_size=*/64, on_loaded);   // decodes and resizes
//   frames policy::Normalizer norm = data.fit_normalizer();                   // training-set
//   statistics policy::Batch b = data.sample(32, config.train, norm, &rng);
//
// An example is a step t of a flight with 8 frames and 7 commands ahead of it: the current view
// o_t, the clip o_t..o_{t+7} for the frozen encoder's targets, the chunk a_t..a_{t+6}, the state
// s_t and a goal mode drawn from the config's categorical. In image-goal modes the goal view is the
// frame Δ ~ U[0.5, 4] s ahead, or the flight's goal view when that is past the end. Both views get
// photometric jitter. Everything here is plain C++: the tensors are made in the trainer.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "engine/core/rng.h"
#include "engine/eval/demonstrations.h"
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
};

/// What examples carry beyond Skytopia's needs, for the baselines: context views one query (7
/// steps) apart, as the agent sees them in flight, and future positions for waypoint policies.
struct ExampleExtras {
  int context_frames = 0;
  int waypoints = 0;
  int waypoint_spacing = 10;     ///< steps; positions past the flight's end stay at its last row
  bool context_actions = false;  ///< for recurrent models, which step through the context
};
/// The extras a config's method trains on.
ExampleExtras example_extras(const Config& config);

/// The 13-d state the policy sees: normalised, with the goal vector (dims 6..8) zeroed unless
/// `point_goal`, and velocity and attitude zeroed unless `n.proprioception`. Training and
/// deployment share it.
std::array<float, ModelConfig::kStateDims> policy_state(
    const Normalizer& n, std::span<const float, ModelConfig::kStateDims> raw, bool point_goal);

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
  /// Steps that have a full clip and chunk ahead of them.
  size_t examples() const { return examples_.size(); }
  int image_size() const { return size_; }

  /// Which flight and step example `index` is, and that flight's recorded rows (for probes).
  std::pair<int, int> example_at(size_t index) const {
    return {examples_[index].flight, examples_[index].step};
  }
  const eval::FlightSteps& flight_steps(int flight) const { return flights_[flight].steps; }

  /// Action extrema and state moments over every step.
  Normalizer fit_normalizer() const;
  /// `batch` random examples.
  Batch sample(int batch, const TrainConfig& train, const Normalizer& norm, core::Rng* rng) const;
  /// Example `index` (0..examples()-1) with a fixed goal mode and Δ, without jitter: for probes
  /// and evaluation losses, which must not depend on randomness.
  /// The Δ both use: 2 s, the middle of training's U[0.5, 4].
  static constexpr int kFixedGoalAheadSteps = 100;
  void fill(size_t index, bool point_goal, bool image_goal, int goal_ahead_steps,
            const Normalizer& norm, Batch* out) const;

 private:
  struct Flight {
    eval::FlightSteps steps;
    std::vector<uint8_t> frames;  ///< [rows][S][S][3] resized
    std::vector<uint8_t> goal;    ///< [S][S][3]
  };
  struct Example {
    int flight;
    int step;
  };
  void append(const Example& e, bool point_goal, bool image_goal, int goal_ahead_steps,
              const Normalizer& norm, float jitter, core::Rng* rng, Batch* out) const;
  const uint8_t* frame(const Flight& f, int step) const;

  int size_;
  ExampleExtras extras_;
  std::vector<Flight> flights_;
  std::vector<Example> examples_;
};

}  // namespace skytopia::policy
