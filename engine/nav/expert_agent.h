// The privileged expert: flies the planner's shortest path the way the paper's demonstrations do.
//
//   nav::OccupancyGrid grid = nav::OccupancyGrid::from_sdf(...);
//   nav::ExpertAgent expert(&scene.sdf);
//   runner.run(episode, expert, eval::GoalMode::kPoint, seed);
//
// It tracks the episode's reference path (the smoothed A* path) with a lookahead point. Its speed
// is the smallest of the cruise speed, a clearance limit (slower near surfaces, from the SDF), a
// curvature limit (it brakes before each corner to a speed set by the turn angle) and a stopping
// profile towards the goal, and it slows while its heading is far off the path, so the camera looks
// where the drone goes. Yaw follows the path tangent at no more than 1 rad/s. It reads the true
// vehicle state (Observation::vehicle) and never looks at images, and it is queried every control
// step (a chunk of one command).
//
// Given the occupancy grid, it can also act from any state, as DART and DAgger need of a labeller:
// when its path is not free on the grid, when the drone is more than `replan_distance` off it, or
// when the way to the lookahead point is not free, it plans A* again from its current cell (from
// the nearest free cell when it is inside the inflated margin) and follows that path.
//
//   nav::ExpertAgent labeller(&scene.sdf, {}, &grid);
#pragma once

#include <vector>

#include "engine/eval/agent.h"
#include "engine/nav/occupancy_grid.h"
#include "engine/scene/sdf.h"

namespace skytopia::nav {

struct ExpertOptions {
  float cruise_speed = 2.5f;  ///< m/s
  float max_yaw_rate = 1.0f;  ///< rad/s
  float yaw_gain = 2.5f;      ///< 1/s, heading error to yaw rate
  float lookahead = 0.5f;     ///< m, plus lookahead_per_mps · speed
  float lookahead_per_mps = 0.3f;
  float deceleration = 1.2f;      ///< m/s², braking for corners and the goal
  float min_corner_speed = 0.4f;  ///< m/s at a 90° turn or sharper
  float clearance_slow = 0.3f;    ///< m: below this clearance, crawl at min_corner_speed
  float clearance_fast = 1.0f;    ///< m: above this clearance, no clearance limit
  float stop_distance = 0.1f;     ///< m from the goal where the velocity command becomes zero
  float settle_distance = 0.6f;   ///< m from the goal where yaw turns to the last segment's heading
  float replan_distance = 0.4f;   ///< m off the path that makes an expert with a grid replan
  int replan_every = 10;          ///< control steps at least between two replans
};

class ExpertAgent : public eval::Agent {
 public:
  /// `sdf` (the scene's) must outlive the agent.
  /// `sdf` (the scene's) and `grid`, when given, must outlive the agent.
  explicit ExpertAgent(const scene::Sdf* sdf, ExpertOptions options = {},
                       const OccupancyGrid* grid = nullptr);

  std::string name() const override { return "expert"; }
  bool uses_images() const override { return false; }
  bool uses_seed() const override { return false; }
  void reset(const eval::Episode& episode, eval::GoalMode mode, uint64_t seed) override;
  std::vector<physics::Command> act(const eval::Observation& observation) override;

  /// The speed the expert wants at arc length `s` along its path (without the clearance and
  /// heading limits): cruise, corner braking and the stop at the goal.
  float profile_speed(float s) const;
  /// Replans since the last reset.
  int replans() const { return replans_; }

 private:
  void set_path(std::vector<Eigen::Vector3f> path);
  Eigen::Vector3f point_on_path(float s) const;
  /// Plans from `p` to the goal on the grid; false (path kept) when there is no way.
  bool replan(const Eigen::Vector3f& p);
  const scene::Sdf* sdf_;
  ExpertOptions options_;
  const OccupancyGrid* grid_;
  int since_replan_ = 0;
  int replans_ = 0;
  std::vector<Eigen::Vector3f> path_;
  std::vector<float> s_;             // arc length at each path vertex
  std::vector<float> corner_speed_;  // speed limit at each vertex
  float progress_ = 0.f;             // monotone progress along the path, m
};

}  // namespace skytopia::nav
