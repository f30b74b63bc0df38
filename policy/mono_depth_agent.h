// A navigator whose only sensor is its camera: the monocular depth network (policy/depth_net.h)
// turns each view into a depth plane, and the reactive rule of engine/nav/reactive_agent.h flies
// through the free space that plane shows, toward the goal vector in point-goal mode and straight
// on otherwise. It has no map, no memory and no privileged input, so it measures what a learned
// pathway from pixels to geometry gives a policy: beside `reactive-depth` (the same rule on the
// renderer's true depth) it separates seeing from deciding.
//
//   policy::MonoDepthAgent agent("assets/depth/reactive-mono.pt");  // eval's "reactive-mono"
//   runner.run(episode, agent, eval::GoalMode::kFree, seed);
//   const render::Frame& seen = agent.last_depth();   // what it believed at its last query
//   render::Frame depth = agent.see(view);             // the same for any view
//
// With a map (`map-mono`) it flies nav::MapNavigator on the same depth: it remembers what it saw
// and plans around it, as `map-depth` does on the true depth.
//
//   policy::MonoDepthAgent mapping("assets/depth/reactive-mono.pt", /*with_map=*/true);
//
// This header is torch-free.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/eval/agent.h"
#include "engine/nav/map_navigator.h"
#include "engine/nav/reactive_agent.h"
#include "engine/render/frame.h"

namespace skytopia::policy {

class MonoDepthAgent : public eval::Agent {
 public:
  /// Throws core::InputError naming `depth_net` when it is not a depth-net file.
  explicit MonoDepthAgent(const std::string& depth_net, bool with_map = false);
  ~MonoDepthAgent() override;
  std::string name() const override { return map_ ? "map-mono" : "reactive-mono"; }
  bool uses_seed() const override { return false; }
  void reset(const eval::Episode&, eval::GoalMode, uint64_t) override;
  /// A chunk of eval::kChunkSize equal commands from the predicted depth and the state.
  std::vector<physics::Command> act(const eval::Observation& observation) override;
  /// map-mono's map, track and plan (nav::MapNavigator::picture); nullopt for reactive-mono.
  std::optional<render::Frame> picture() const override;
  /// The depth plane (metres, 0: nothing within 25.5 m) predicted at the last act.
  const render::Frame& last_depth() const { return depth_; }
  /// The network's depth of `view` (any size) as an S×S frame, the way act() sees it.
  render::Frame see(const render::Frame& view);

 private:
  struct Net;
  std::unique_ptr<Net> net_;
  nav::ReactiveOptions options_;
  std::optional<nav::MapNavigator> map_;
  render::Frame depth_;
};

}  // namespace skytopia::policy
