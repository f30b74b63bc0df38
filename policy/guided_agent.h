// A learned policy guided by a map: map-mono's eyes and planner choose where to go, and the policy
// flies there. Each query, the depth network sees the view, nav::MapNavigator maps what
// it shows and plans toward the point goal, and the pilot (any learned agent) is given the plan's
// lookahead point as its goal vector, at the distance still to fly, so that it cruises along the
// plan and stops only at the goal. The pilot's commands are executed as they are: the map never
// overrides them. It is the hierarchy of ViNT and NoMaD (a planner picks subgoals, the policy
// reaches them), with a metric map in place of their topological graph.
//
//   std::unique_ptr<eval::Agent> pilot = policy::baselines::make_learned_agent(
//       {.checkpoint = "assets/policy/skytopia-subgoal-reactive.pt"});
//   policy::GuidedAgent agent("assets/depth/reactive-mono.pt", std::move(pilot));
//   runner.run(episode, agent, eval::GoalMode::kPoint, seed);  // eval's "skytopia-map"
//
// Without a point goal there is no position to map from: the pilot is sent `free_aim` m along the
// bearing the reactive rule would fly on the same depth (still a point goal to the pilot, and the
// goal view too in image-goal mode).
//
// This header is torch-free.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/eval/agent.h"
#include "engine/nav/map_navigator.h"
#include "policy/mono_depth_agent.h"

namespace skytopia::policy {

class GuidedAgent : public eval::Agent {
 public:
  /// Throws core::InputError naming `depth_net` when it is not a depth-net file. An empty `name`
  /// is the pilot's name with "-map" after it.
  GuidedAgent(const std::string& depth_net, std::unique_ptr<eval::Agent> pilot,
              std::string name = {});
  std::string name() const override { return name_; }
  bool uses_seed() const override { return pilot_->uses_seed(); }
  void reset(const eval::Episode& episode, eval::GoalMode mode, uint64_t seed) override;
  /// The pilot's commands for the observation with its goal vector replaced by the aim.
  std::vector<physics::Command> act(const eval::Observation& observation) override;
  /// The map, the track and the plan (nav::MapNavigator::picture); nullopt before a point goal.
  std::optional<render::Frame> picture() const override { return navigator_.picture(); }

 private:
  Eigen::Vector2f aim(const render::Frame& depth, const eval::Observation& obs);

  MonoDepthAgent eyes_;
  nav::MapNavigator navigator_;
  std::unique_ptr<eval::Agent> pilot_;
  std::string name_;
  nav::ReactiveOptions reactive_;
  float free_aim_ = 4.f;  ///< m: how far along the open bearing a goal-free pilot is sent
};

}  // namespace skytopia::policy
