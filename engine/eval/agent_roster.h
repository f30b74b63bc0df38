// The agents a program offers, by name: what the ground station is handed, so that it flies
// policies without linking any policy code (server/agents makes the roster `serve` uses).
//
//   eval::AgentRoster r = server::agents::roster();
//   r.check(request.agent, "agent");                  // core::InputError naming "agent"
//   std::unique_ptr<eval::Agent> a = r.make(request.agent, scene);
//   for (const eval::AgentInfo& info : r.agents) ...  // the default first
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/eval/agent.h"

namespace skytopia::scene {
struct Scene;
}

namespace skytopia::eval {

struct AgentInfo {
  std::string name{};
  std::string description{};  ///< one line, for --help and the browser
  bool privileged = false;    ///< reads the true state and the map (the expert)
  std::string checkpoint{};   ///< a learned policy's weights; empty for the built-in agents
};

struct AgentRoster {
  std::vector<AgentInfo> agents;  ///< every agent `make` knows, the default first
  /// Throws core::InputError naming `input` (the caller's name for the field or flag) unless
  /// `name` can be made.
  std::function<void(const std::string& name, const std::string& input)> check;
  /// A fresh agent for `scene`, which must outlive it.
  std::function<std::unique_ptr<Agent>(const std::string& name, const scene::Scene& scene)> make;
};

}  // namespace skytopia::eval
