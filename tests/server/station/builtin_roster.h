// The agents a station test can fly without linking the policy: the expert and the goal follower
// (the two built-in agents of server/agents' roster, made the same way). Tests that need only
// these link no torch, so they also build and run under ThreadSanitizer (the tsan preset).
//
//   so.agents = testing::builtin_roster();
#pragma once

#include <memory>
#include <string>

#include "engine/core/error.h"
#include "engine/eval/agent_roster.h"
#include "engine/eval/goal_follower.h"
#include "engine/nav/expert_agent.h"
#include "engine/scene/scene_folder.h"

namespace skytopia::server::testing {

inline eval::AgentRoster builtin_roster() {
  eval::AgentRoster r;
  r.agents = {{.name = "expert", .description = "the privileged A* expert", .privileged = true},
              {.name = "goal-follower", .description = "flies straight at the goal vector"}};
  r.check = [](const std::string& name, const std::string& input) {
    if (name != "expert" && name != "goal-follower")
      throw core::InputError(input, "unknown agent '" + name + "'");
  };
  r.make = [](const std::string& name, const scene::Scene& scene) -> std::unique_ptr<eval::Agent> {
    if (name == "expert") return std::make_unique<nav::ExpertAgent>(&scene.sdf);
    return std::make_unique<eval::GoalFollowerAgent>();
  };
  return r;
}

}  // namespace skytopia::server::testing
