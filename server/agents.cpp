#include "server/agents.h"

#include "engine/core/error.h"
#include "engine/nav/expert_agent.h"

namespace skytopia::server {

std::vector<std::string> agent_names() { return {"expert"}; }

void check_agent_name(const std::string& name) {
  for (const std::string& n : agent_names())
    if (n == name) return;
  std::string known;
  for (const std::string& n : agent_names()) known += (known.empty() ? "" : ", ") + n;
  throw core::InputError("--agent", "unknown agent '" + name + "' (known: " + known + ")");
}

std::unique_ptr<eval::Agent> make_agent(const std::string& name, const scene::Scene& scene) {
  check_agent_name(name);
  return std::make_unique<nav::ExpertAgent>(&scene.sdf);
}

}  // namespace skytopia::server
