// Runs one agent through one episode in closed loop, with the termination rules of DESIGN.md.
//
//   eval::EpisodeRunner runner(scene, renderer.get());          // renderer may be null for agents
//   eval::EpisodeResult r = runner.run(episode, agent, eval::GoalMode::kPoint, seed);
//   r.outcome.termination == eval::Termination::kSuccess ...
//
// Each control step (50 Hz): when the last chunk is used up the runner renders the view (if the
// agent uses images), builds the Observation and asks the agent for a new chunk; it then sets the
// next command and advances the physics two 100 Hz steps, checking collision (SDF below the body
// radius) and out-of-bounds after each. After the step it ends the episode with success when the
// drone is within 0.5 m of the goal and slower than 0.2 m/s, or with a timeout after 3000 steps.
// In image-goal mode the goal view is the first subgoal of the reference path that lies ahead of
// the drone's progress along it, rendered at the subgoal's pose, so it advances as the drone does.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "engine/eval/agent.h"
#include "engine/eval/metrics.h"
#include "engine/eval/perturbation.h"
#include "engine/eval/vehicle.h"
#include "engine/physics/quadrotor.h"
#include "engine/render/camera.h"
#include "engine/render/renderer.h"
#include "engine/scene/scene_folder.h"

namespace skytopia::eval {

struct RunnerOptions {
  int max_steps = kMaxSteps;
  physics::QuadrotorParams vehicle;
  physics::CommandLimits limits = physics::CommandLimits::expert();
  render::Intrinsics camera = render::Intrinsics::from_fov(
      render::kDefaultFovDeg, render::kDefaultSize, render::kDefaultSize);
  render::CameraMount mount;
  Perturbation perturbation = Perturbation::kNone;
  /// Render the view every `render_every` control steps even when the agent is not queried (for
  /// recording and streaming); 0 renders only for queries of agents that use images.
  int render_every = 0;
  /// Metres ahead of the drone's progress along the reference path for the image-goal subgoal.
  float subgoal_lead = 0.5f;
  /// Control steps flown on after arrival before the episode ends with success: 0 in evaluation;
  /// collection records the expert holding position, so that policies see how to stop.
  int hold_steps = 0;
  /// Render the expected depth with every view (collection stores it as a training target).
  bool render_depth = false;
};

/// One control step as the runner saw it, given to the step callback.
struct StepRecord {
  int step = 0;                          ///< 1-based: the state after this many control steps
  physics::State state;                  ///< after the step
  physics::Command command;              ///< the command executed during the step
  eval::StateVector state_vector{};      ///< the 13-d state before the step (what the agent saw)
  const render::Frame* frame = nullptr;  ///< the view before the step, if one was rendered
  const render::Frame* goal_image = nullptr;  ///< image-goal view, if any
  bool queried = false;                       ///< the agent was asked for a new chunk at this step
  float clearance = 0.f;                      ///< SDF at the body centre after the step, m
  float goal_distance = 0.f;                  ///< m
};

struct EpisodeResult {
  std::string episode_id;
  std::string scene_id;
  std::string agent;
  GoalMode mode = GoalMode::kPoint;
  uint64_t seed = 0;
  EpisodeOutcome outcome;
  std::vector<Eigen::Vector3f> trajectory;  ///< position at the start and after every step
  int queries = 0;                          ///< act() calls
};

class EpisodeRunner {
 public:
  /// `scene` needs its spec, SDF and (for agents that use images) Gaussians; `renderer` must
  /// already hold the scene's cloud, or be null when no agent that uses images will run.
  EpisodeRunner(const scene::Scene& scene, render::Renderer* renderer, RunnerOptions options = {});

  /// Throws core::InputError naming the episode when it belongs to another scene or its start is
  /// inside an obstacle or out of bounds, and naming the agent when it reads the true depth
  /// (Agent::uses_depth) and `remote` is given. `on_step` may return false to stop the episode
  /// (Termination::kStopped). `remote` flies another vehicle instead of the simulated one (its
  /// views replace the renderer's; the renderer still draws image-goal views, when there is one).
  EpisodeResult run(const Episode& episode, Agent& agent, GoalMode mode, uint64_t seed,
                    const std::function<bool(const StepRecord&)>& on_step = {},
                    Vehicle* remote = nullptr);

  const RunnerOptions& options() const { return options_; }

 private:
  const scene::Scene& scene_;
  render::Renderer* renderer_;
  RunnerOptions options_;
};

/// The goal view of an image-goal flight: the camera of `options` at `position`, level, facing
/// `yaw`. The runner renders its subgoals' views with it, and the ground station its goal previews.
render::Frame render_goal_view(render::Renderer& renderer, const RunnerOptions& options,
                               const Eigen::Vector3f& position, float yaw);

/// Progress along a polyline: the arc length of the point on it nearest to p.
float progress_along(const std::vector<Eigen::Vector3f>& path, const Eigen::Vector3f& p);

/// The image-goal subgoal shown at `position`, given the one shown before (`current`, 0 at the
/// start): the first subgoal more than `lead` metres ahead of the drone's progress along the
/// reference path, never an earlier one than before. The runner and collection share it.
size_t subgoal_shown(const Episode& episode, const Eigen::Vector3f& position, float lead,
                     size_t current);

}  // namespace skytopia::eval
