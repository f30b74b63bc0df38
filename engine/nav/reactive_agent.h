// A reactive navigator that sees geometry perfectly and remembers nothing: it reads the true depth
// of its current view (the renderer's, a privileged sensor) and the goal vector, never the map or
// the true state. It measures what seeing alone can do on a benchmark: where it succeeds, a policy
// that learns the depth from its pixels could; where it fails, the episode needs a map or memory.
// Its commands are a function of the view and the goal, so, unlike the A* expert's, they are a
// target a policy can learn from the view.
//
//   nav::ReactiveAgent agent;          // eval, serve and compare know it as "reactive-depth"
//   runner.run(episode, agent, eval::GoalMode::kPoint, seed);   // the runner renders the depth
//
// Each query: the view's depth pixels become points in the level heading frame; those within
// `band` of the drone's height are obstacles. For each bearing in the field of view it finds how
// far a corridor of `half_width` stays free, and flies along the open bearing nearest the goal's,
// turning to face it, at a speed its free distance allows. A goal outside the field of view is
// turned to on the spot. Without a point goal it flies the open bearing nearest straight ahead.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "engine/eval/agent.h"
#include "engine/render/camera.h"
#include "engine/render/frame.h"

namespace skytopia::nav {

struct ReactiveOptions {
  render::Intrinsics camera = render::Intrinsics::from_fov(
      render::kDefaultFovDeg, render::kDefaultSize, render::kDefaultSize);
  render::CameraMount mount;  ///< the runner's defaults, which render the view
  float band = 0.3f;          ///< m above and below the drone that count as obstacles
  float half_width = 0.3f;    ///< m: half the corridor a bearing must keep free
  float range = 4.f;          ///< m: obstacles farther away are ignored
  float lookahead = 2.f;      ///< m free (or to the goal) that makes a bearing open
  float margin = 0.5f;        ///< m kept from the nearest obstacle along the flown bearing
  float edge = 0.1f;          ///< rad kept inside each edge of the field of view
  float cruise_speed = 1.0f;  ///< m/s, the deployment limit
  float speed_gain = 0.8f;    ///< 1/s: speed = gain × (free − margin), and gain × goal distance
  float yaw_gain = 2.5f;      ///< 1/s, bearing to yaw rate
  float max_yaw_rate = 1.0f;  ///< rad/s
  int stride = 2;             ///< every stride-th pixel row and column is read
};

/// The yaw (rad, left positive) of a body whose rotation into the world is `body`: where its x
/// axis points, seen from above.
inline float yaw_of(const Eigen::Matrix3f& body) { return std::atan2(body(1, 0), body(0, 0)); }

/// The depth pixels of `view` as points (x forward, y left, m) in the level frame of a body with
/// `attitude` (its yaw removed), keeping those within options.band of the camera's height and
/// options.range of it. `view` must carry its depth plane.
std::vector<Eigen::Vector2f> obstacle_points(const render::Frame& view,
                                             const Eigen::Quaternionf& attitude,
                                             const ReactiveOptions& options);

/// How far along `bearing` (rad, left positive) a corridor of `half_width` stays clear of
/// `points`, at most `range`.
float free_distance(const std::vector<Eigen::Vector2f>& points, float bearing, float half_width,
                    float range);

/// The command toward `goal` (body frame x, y; nullopt without a point goal) given the obstacle
/// points and the field of view's half angle.
physics::Command reactive_command(const std::vector<Eigen::Vector2f>& points,
                                  const std::optional<Eigen::Vector2f>& goal, float half_fov,
                                  const ReactiveOptions& options);

/// The command for `obs` (its attitude, and its goal vector in point-goal mode) on the depth plane
/// of `view`: obs.image itself, or a depth predicted from it (policy/mono_depth_agent.h).
physics::Command reactive_command(const render::Frame& view, const eval::Observation& obs,
                                  const ReactiveOptions& options);

class ReactiveAgent : public eval::Agent {
 public:
  explicit ReactiveAgent(ReactiveOptions options = {}) : options_(options) {}
  std::string name() const override { return "reactive-depth"; }
  bool uses_depth() const override { return true; }
  bool uses_seed() const override { return false; }
  void reset(const eval::Episode&, eval::GoalMode, uint64_t) override {}
  /// A chunk of eval::kChunkSize equal commands, from the view's depth and the state's goal vector.
  std::vector<physics::Command> act(const eval::Observation& observation) override;

 private:
  ReactiveOptions options_;
};

}  // namespace skytopia::nav
