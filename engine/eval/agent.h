// The Agent interface every navigator implements: policies, baselines and the privileged expert.
//
//   agent.reset(episode, eval::GoalMode::kPoint, seed);
//   while (running) {
//     std::vector<physics::Command> chunk = agent.act(observation);   // 1..N commands, 50 Hz
//     ...the runner executes the whole chunk, then asks again...
//   }
//
// Observations follow DESIGN.md: the 256² RGB view, the 13-d state (body linear and angular
// velocity, the body-frame goal vector, zero when the metric goal is masked, and the orientation
// quaternion w, x, y, z) and, in image-goal mode, the current goal view. `vehicle` is the true
// state: only the privileged expert may read it.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/eval/episode.h"
#include "engine/physics/quadrotor.h"
#include "engine/render/frame.h"

namespace skytopia::eval {

/// Commands per policy query (DESIGN.md): a chunk of 7, so policies run at about 7 Hz.
inline constexpr int kChunkSize = 7;
inline constexpr int kStateSize = 13;
using StateVector = std::array<float, kStateSize>;

/// Point goal: the goal vector is in the state (m^p = 1). Image goal: a goal view is given
/// (m^g = 1). Goal-free: neither; the goal is used only for the metrics.
enum class GoalMode { kPoint, kImage, kFree };

/// "point", "image" or "free".
std::string_view goal_mode_name(GoalMode mode);
/// The inverse of goal_mode_name; nullopt for anything else.
std::optional<GoalMode> parse_goal_mode(std::string_view text);

/// The 13-d state of `s`; the goal vector is zero unless `goal` is given.
StateVector state_vector(const physics::State& s, const Eigen::Vector3f* goal);

struct Observation {
  int step = 0;                               ///< control steps since the start
  const render::Frame* image = nullptr;       ///< current view; null if the agent uses none
  const render::Frame* goal_image = nullptr;  ///< image-goal mode only
  StateVector state{};
  bool point_goal = false;  ///< m^p
  bool image_goal = false;  ///< m^g
  physics::State vehicle;   ///< privileged: the expert's alone
};

class Agent {
 public:
  virtual ~Agent() = default;
  virtual std::string name() const = 0;
  /// False for agents that never look at images (the expert), so the runner can skip rendering.
  virtual bool uses_images() const { return true; }
  /// True for agents that read the view's true depth plane (a privileged sensor): the runner then
  /// renders it with every view.
  virtual bool uses_depth() const { return false; }
  /// False for agents that draw nothing from the seed they are reset with, so that every seed
  /// flies the same episode the same way: eval then flies one seed and copies it to the rest.
  virtual bool uses_seed() const { return true; }
  /// Called before every episode. `seed` drives any randomness the agent has.
  virtual void reset(const Episode& episode, GoalMode mode, uint64_t seed) = 0;
  /// The next commands, at least one. The runner executes all of them before asking again.
  virtual std::vector<physics::Command> act(const Observation& observation) = 0;
  /// What the agent made of its last flight, as a picture (a map agent's map and track), or
  /// nullopt for agents that keep nothing to show: `eval --pictures` writes it beside the results.
  virtual std::optional<render::Frame> picture() const { return std::nullopt; }
};

}  // namespace skytopia::eval
