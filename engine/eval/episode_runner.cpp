#include "engine/eval/episode_runner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>

#include "engine/core/error.h"
#include "engine/physics/contact.h"

namespace skytopia::eval {

float progress_along(const std::vector<Eigen::Vector3f>& path, const Eigen::Vector3f& p) {
  float best_d = std::numeric_limits<float>::infinity(), best_s = 0.f, s = 0.f;
  for (size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector3f a = path[i - 1], ab = path[i] - a;
    const float len = ab.norm();
    const float t = len > 0.f ? std::clamp((p - a).dot(ab) / (len * len), 0.f, 1.f) : 0.f;
    const float d = (a + t * ab - p).norm();
    if (d < best_d) best_d = d, best_s = s + t * len;
    s += len;
  }
  return best_s;
}

size_t subgoal_shown(const Episode& episode, const Eigen::Vector3f& position, float lead,
                     size_t current) {
  const float s = progress_along(episode.reference_path, position);
  while (current + 1 < episode.subgoals.size() && episode.subgoals[current].path_s < s + lead)
    ++current;
  return current;
}

EpisodeRunner::EpisodeRunner(const scene::Scene& scene, render::Renderer* renderer,
                             RunnerOptions options)
    : scene_(scene), renderer_(renderer), options_(std::move(options)) {}

render::Frame render_goal_view(render::Renderer& renderer, const RunnerOptions& options,
                               const Eigen::Vector3f& position, float yaw) {
  const Eigen::Quaternionf level(Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()));
  return renderer.render(render::Camera::from_body(options.camera, position, level, options.mount));
}

namespace {

// Throws core::InputError naming the episode when it is not of `scene`, or its start is not free.
void check_episode(const scene::Scene& scene, const Episode& episode, float radius) {
  const std::string where = "episode " + episode.episode_id;
  if (episode.scene_id != scene.spec.id)
    throw core::InputError(
        where, "belongs to scene '" + episode.scene_id + "', not '" + scene.spec.id + "'");
  switch (physics::check_contact(scene.sdf, scene.spec.bounds, episode.start_position, radius)) {
    case physics::Contact::kCollision: {
      char clearance[64];
      std::snprintf(clearance, sizeof clearance, "%.2f m, under the body radius %.2f m",
                    scene.sdf.value(episode.start_position), radius);
      throw core::InputError(
          where, std::string("start is inside an obstacle (clearance ") + clearance + ")");
    }
    case physics::Contact::kOutOfBounds:
      throw core::InputError(where, "start is outside the scene bounds");
    case physics::Contact::kNone:
      break;
  }
}

// The outcome of a flown trajectory.
void finish(EpisodeResult* r, Termination end, int steps, const Eigen::Vector3f& goal) {
  r->outcome.termination = end;
  r->outcome.steps = steps;
  r->outcome.final_distance = (r->trajectory.back() - goal).norm();
  r->outcome.min_distance = min_distance(r->trajectory, goal);
  r->outcome.path_length = path_length(r->trajectory);
}

}  // namespace

EpisodeResult EpisodeRunner::run(const Episode& episode, Agent& agent, GoalMode mode, uint64_t seed,
                                 const std::function<bool(const StepRecord&)>& on_step,
                                 Vehicle* remote) {
  check_episode(scene_, episode, options_.vehicle.radius);
  const bool images = agent.uses_images() || options_.render_every > 0;
  if (images && renderer_ == nullptr && remote == nullptr)
    throw core::InputError("episode " + episode.episode_id,
                           "agent " + agent.name() + " needs a renderer");

  if (agent.uses_depth() && remote != nullptr)
    throw core::InputError("agent " + agent.name(),
                           "reads its view's true depth, which a remote vehicle's views lack");
  std::optional<SimVehicle> local;
  RunnerOptions vehicle_options = options_;
  vehicle_options.render_depth |= agent.uses_depth();
  if (!remote) local.emplace(scene_, renderer_, vehicle_options);
  Vehicle& drone = remote ? *remote : *local;
  drone.reset(episode);
  agent.reset(episode, mode, seed);
  Perturber perturber(options_.perturbation, core::Rng(seed).fork(0x9e7).next());

  EpisodeResult result;
  result.episode_id = episode.episode_id;
  result.scene_id = episode.scene_id;
  result.agent = agent.name();
  result.mode = mode;
  result.seed = seed;
  result.outcome.geodesic = episode.geodesic_distance;
  result.trajectory.push_back(episode.start_position);

  const Eigen::Vector3f goal = episode.goal_position;
  const bool point_goal = mode == GoalMode::kPoint;
  const bool image_goal = mode == GoalMode::kImage && !episode.subgoals.empty();
  // Goal views are rendered once per subgoal, level, at the subgoal's heading.
  std::vector<std::unique_ptr<render::Frame>> goal_views(episode.subgoals.size());
  size_t subgoal = 0;

  std::vector<physics::Command> chunk;
  size_t next = 0;
  Termination end = Termination::kTimeout;
  int step = 0;
  int arrived = -1;  // the step at which the success condition first held
  while (step < options_.max_steps) {
    const physics::State before = drone.state();
    const bool query = next >= chunk.size();
    const bool render_now = (query && agent.uses_images()) ||
                            (options_.render_every > 0 && step % options_.render_every == 0);
    render::Frame view;
    if (render_now) {
      view = drone.view();
      perturber.apply(&view, before.body_velocity());
    }
    const render::Frame* goal_view = nullptr;
    if (image_goal) {
      subgoal = subgoal_shown(episode, before.position, options_.subgoal_lead, subgoal);
      if (!goal_views[subgoal] && renderer_) {
        const Subgoal& g = episode.subgoals[subgoal];
        goal_views[subgoal] = std::make_unique<render::Frame>(
            render_goal_view(*renderer_, options_, g.position, g.yaw));
      }
      goal_view = goal_views[subgoal].get();
    }
    const StateVector state = state_vector(before, point_goal ? &goal : nullptr);
    if (query) {
      Observation obs;
      obs.step = step;
      obs.image = render_now ? &view : nullptr;
      obs.goal_image = goal_view;
      obs.state = state;
      obs.point_goal = point_goal;
      obs.image_goal = image_goal;
      obs.vehicle = before;
      chunk = agent.act(obs);
      SKY_DEMAND(!chunk.empty());
      next = 0;
      ++result.queries;
    }
    const physics::Contact hit = drone.step(chunk[next++]);
    const bool contact = hit != physics::Contact::kNone;
    if (contact)
      end =
          hit == physics::Contact::kCollision ? Termination::kCollision : Termination::kOutOfBounds;
    ++step;
    const physics::State after = drone.state();
    result.trajectory.push_back(after.position);
    const float distance = (after.position - goal).norm();
    if (on_step) {
      StepRecord rec;
      rec.step = step;
      rec.state = after;
      rec.command = drone.command();
      rec.state_vector = state;
      rec.frame = render_now ? &view : nullptr;
      rec.goal_image = goal_view;
      rec.queried = query;
      rec.clearance = scene_.sdf.value(after.position);
      rec.goal_distance = distance;
      if (!on_step(rec) && !contact) {
        end = Termination::kStopped;
        break;
      }
    }
    if (contact) break;
    if (arrived < 0 && distance <= kSuccessDistance && after.velocity.norm() < kSuccessSpeed)
      arrived = step;
    if (arrived >= 0 && step - arrived >= options_.hold_steps) {
      end = Termination::kSuccess;
      break;
    }
  }
  // The step limit may fall inside the hold after an arrival, which is still a success.
  if (end == Termination::kTimeout && arrived >= 0) end = Termination::kSuccess;
  finish(&result, end, step, goal);
  return result;
}

}  // namespace skytopia::eval
