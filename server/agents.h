// The agents the command line and the server can fly, by name.
//
//   std::unique_ptr<eval::Agent> a = server::make_agent("expert", scene);
//   for (const std::string& n : server::agent_names()) ...
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/eval/agent.h"
#include "engine/scene/scene_folder.h"

namespace skytopia::server {

/// Every agent make_agent knows.
std::vector<std::string> agent_names();

/// Throws core::InputError naming --agent unless `name` is in agent_names().
void check_agent_name(const std::string& name);

/// A fresh agent for `scene` (which must outlive it). Throws core::InputError naming --agent for
/// an unknown name.
std::unique_ptr<eval::Agent> make_agent(const std::string& name, const scene::Scene& scene);

}  // namespace skytopia::server
