#include "server/agents.h"

#include "engine/core/error.h"
#include "engine/eval/goal_follower.h"
#include "engine/nav/expert_agent.h"

namespace skytopia::server {

const std::vector<AgentInfo>& agents() {
  static const std::vector<AgentInfo> all = {
      {"expert", "the privileged A* expert: true state and map, the demonstrations' pilot", true},
      {"goal-follower", "turns to the goal vector and flies straight at it (no map, no images)",
       false},
  };
  return all;
}

std::vector<std::string> agent_names() {
  std::vector<std::string> names;
  for (const AgentInfo& a : agents()) names.push_back(a.name);
  return names;
}

void check_agent_name(const std::string& name) {
  for (const std::string& n : agent_names())
    if (n == name) return;
  std::string known;
  for (const std::string& n : agent_names()) known += (known.empty() ? "" : ", ") + n;
  throw core::InputError("--agent", "unknown agent '" + name + "' (known: " + known + ")");
}

std::unique_ptr<eval::Agent> make_agent(const std::string& name, const scene::Scene& scene) {
  check_agent_name(name);
  if (name == "goal-follower") return std::make_unique<eval::GoalFollowerAgent>();
  return std::make_unique<nav::ExpertAgent>(&scene.sdf);
}

}  // namespace skytopia::server
