// The agents the command line and the server can fly, by name.
//
//   std::unique_ptr<eval::Agent> a = server::make_agent("expert", scene);
//   for (const server::AgentInfo& a : server::agents()) ...
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/eval/agent.h"
#include "engine/scene/scene_folder.h"

namespace skytopia::server {

struct AgentInfo {
  std::string name;
  std::string description;  ///< one line, for --help and the browser
  bool privileged = false;  ///< reads the true state and the map (the expert)
};

/// Every agent make_agent knows, the default first.
const std::vector<AgentInfo>& agents();
std::vector<std::string> agent_names();

/// Throws core::InputError naming --agent unless `name` is in agent_names().
void check_agent_name(const std::string& name);

/// A fresh agent for `scene` (which must outlive it). Throws core::InputError naming --agent for
/// an unknown name.
std::unique_ptr<eval::Agent> make_agent(const std::string& name, const scene::Scene& scene);

}  // namespace skytopia::server
