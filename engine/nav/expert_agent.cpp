#include "engine/nav/expert_agent.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/error.h"
#include "engine/nav/planner.h"
#include "engine/nav/waypoint_tracker.h"

namespace skytopia::nav {

namespace {

constexpr float kPi = 3.14159265358979f;

float heading(const Eigen::Vector3f& d) { return std::atan2(d.y(), d.x()); }

}  // namespace

ExpertAgent::ExpertAgent(const scene::Sdf* sdf, ExpertOptions options, const OccupancyGrid* grid)
    : sdf_(sdf), options_(options), grid_(grid) {}

void ExpertAgent::reset(const eval::Episode& episode, eval::GoalMode, uint64_t) {
  set_path(episode.reference_path.size() >= 2
               ? episode.reference_path
               : std::vector<Eigen::Vector3f>{episode.start_position, episode.goal_position});
  since_replan_ = options_.replan_every;
  replans_ = 0;
  // A path that is not free on the grid (one not planned on it) is replaced at once.
  if (grid_)
    for (size_t i = 1; i < path_.size(); ++i)
      if (!grid_->segment_free(path_[i - 1].head<2>(), path_[i].head<2>())) {
        replan(episode.start_position);
        break;
      }
}

void ExpertAgent::set_path(std::vector<Eigen::Vector3f> path) {
  path_ = std::move(path);
  s_.assign(path_.size(), 0.f);
  for (size_t i = 1; i < path_.size(); ++i) s_[i] = s_[i - 1] + (path_[i] - path_[i - 1]).norm();
  // A corner's speed falls with the turn angle: cruise when straight, the minimum at 90° or more.
  corner_speed_.assign(path_.size(), options_.cruise_speed);
  corner_speed_.back() = 0.f;
  for (size_t i = 1; i + 1 < path_.size(); ++i) {
    const Eigen::Vector3f a = path_[i] - path_[i - 1], b = path_[i + 1] - path_[i];
    const float turn = std::abs(wrap_angle(heading(b) - heading(a)));
    const float t = std::clamp(turn / (0.5f * kPi), 0.f, 1.f);
    corner_speed_[i] =
        options_.cruise_speed + t * (options_.min_corner_speed - options_.cruise_speed);
  }
  progress_ = 0.f;
}

bool ExpertAgent::replan(const Eigen::Vector3f& p) {
  const float z = path_.back().z();
  // Inside the inflated margin, it heads for the nearest free cell within a metre first.
  const std::optional<Eigen::Vector2f> from = nearest_free(*grid_, p.head<2>(), 1.f);
  if (!from) return false;
  const std::optional<Path> plan = plan_path(*grid_, *from, path_.back().head<2>());
  if (!plan) return false;
  std::vector<Eigen::Vector3f> path{Eigen::Vector3f(p.x(), p.y(), z)};
  for (const Eigen::Vector2f& q : plan->points)
    if ((q - path.back().head<2>()).norm() > 1e-4f) path.emplace_back(q.x(), q.y(), z);
  if (path.size() < 2) return false;
  set_path(std::move(path));
  ++replans_;
  return true;
}

Eigen::Vector3f ExpertAgent::point_on_path(float s) const {
  s = std::clamp(s, 0.f, s_.back());
  size_t i = 1;
  while (i + 1 < path_.size() && s_[i] < s) ++i;
  const float len = s_[i] - s_[i - 1];
  const float t = len > 0.f ? (s - s_[i - 1]) / len : 1.f;
  return path_[i - 1] + t * (path_[i] - path_[i - 1]);
}

float ExpertAgent::profile_speed(float s) const {
  float v = options_.cruise_speed;
  for (size_t i = 1; i < path_.size(); ++i) {
    const float ahead = s_[i] - s;
    if (ahead < 0.f) continue;
    // The speed from which braking at `deceleration` reaches the vertex's limit in time.
    v = std::min(
        v, std::sqrt(corner_speed_[i] * corner_speed_[i] + 2.f * options_.deceleration * ahead));
    if (ahead > options_.cruise_speed * options_.cruise_speed / options_.deceleration) break;
  }
  return v;
}

std::vector<physics::Command> ExpertAgent::act(const eval::Observation& obs) {
  SKY_DEMAND(!path_.empty());
  const physics::State& state = obs.vehicle;
  const Eigen::Vector3f p = state.position;

  // Progress: the nearest point on the path within a window ahead of the last progress, so the
  // expert never jumps to a later leg that passes nearby.
  const float window = 3.f;
  float best = std::numeric_limits<float>::infinity();
  float progress = progress_;
  for (size_t i = 1; i < path_.size(); ++i) {
    if (s_[i] < progress_ || s_[i - 1] > progress_ + window) continue;
    const Eigen::Vector3f a = path_[i - 1], ab = path_[i] - a;
    const float len = ab.norm();
    const float t = len > 0.f ? std::clamp((p - a).dot(ab) / (len * len), 0.f, 1.f) : 0.f;
    const float s = s_[i - 1] + t * len;
    const float d = (a + t * ab - p).norm();
    if (s >= progress_ && d < best) best = d, progress = s;
  }
  progress_ = progress;
  ++since_replan_;
  if (grid_ && since_replan_ >= options_.replan_every) {
    const Eigen::Vector3f ahead = point_on_path(progress_ + options_.lookahead);
    if (best > options_.replan_distance || !grid_->segment_free(p.head<2>(), ahead.head<2>())) {
      since_replan_ = 0;
      replan(p);
    }
  }

  const Eigen::Vector3f goal = path_.back();
  Eigen::Vector3f to_goal = goal - p;
  to_goal.z() = 0.f;
  const float speed_now = state.velocity.norm();
  const float lookahead = options_.lookahead + options_.lookahead_per_mps * speed_now;
  const Eigen::Vector3f target = point_on_path(progress_ + lookahead);
  Eigen::Vector3f direction = target - p;
  direction.z() = 0.f;

  float speed = profile_speed(progress_);
  // Stop at the goal: brake along the straight distance to it.
  speed = std::min(speed, std::sqrt(2.f * options_.deceleration *
                                    std::max(0.f, to_goal.norm() - options_.stop_distance)));
  const float clearance = sdf_->value(p);
  const float c = std::clamp(
      (clearance - options_.clearance_slow) / (options_.clearance_fast - options_.clearance_slow),
      0.f, 1.f);
  speed = std::min(
      speed, options_.min_corner_speed + c * (options_.cruise_speed - options_.min_corner_speed));

  // Yaw follows the path tangent ahead; the drone slows while it is turned away from it.
  const float yaw = state.heading();  // the frame commands are given in
  // Close to the goal the lookahead direction swings around, so the heading settles on the path's
  // last segment instead.
  const Eigen::Vector3f last = path_.back() - path_[path_.size() - 2];
  const float desired_yaw = to_goal.norm() < options_.settle_distance ? heading(last)
                            : direction.norm() > 1e-3f                ? heading(direction)
                                                                      : yaw;
  const float yaw_error = wrap_angle(desired_yaw - yaw);
  // Body-frame command in the heading frame (rotate the world vector by -yaw).
  const float cy = std::cos(yaw), sy = std::sin(yaw);
  const Eigen::Vector2f d(cy * direction.x() + sy * direction.y(),
                          -sy * direction.x() + cy * direction.y());
  const bool moving = to_goal.norm() > options_.stop_distance;
  return {steer(d, moving ? speed : 0.f, yaw_error, {options_.yaw_gain, options_.max_yaw_rate})};
}

}  // namespace skytopia::nav
