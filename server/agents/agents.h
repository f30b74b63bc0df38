// The agents the command line and the server can fly, by name.
//
//   std::unique_ptr<eval::Agent> a = agents::make_agent("expert", scene);
//   auto p = agents::make_agent("skytopia", scene, {.checkpoint = "runs/x/deployed.pt"});
//   for (const eval::AgentInfo& a : agents::list()) ...
//
// Built in: the privileged expert and the goal follower. Every trained policy under
// assets/policy/ (NAME.pt, with its sidecar NAME.json) is an agent named NAME; the bundled
// Skytopia policy, assets/policy/skytopia.pt, is the default agent when it is there.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/eval/agent.h"
#include "engine/eval/agent_roster.h"
#include "engine/scene/scene_folder.h"

namespace skytopia::server::agents {

using eval::AgentInfo;

/// Every agent make_agent knows, the default first.
const std::vector<AgentInfo>& list();
std::vector<std::string> names();
/// The first of list(): the bundled policy when it is installed, else the expert.
std::string default_agent();

/// Throws core::InputError naming `input` unless `name` is in names(). `input` is the
/// caller's name for it: a flag on the command line ("--agent"), a field in a request ("agent").
void check_agent_name(const std::string& name, const std::string& input = "--agent");

struct AgentOverrides {
  std::string checkpoint;  ///< fly these weights (eval --checkpoint); the agent's name must be
                           ///< their method's: skytopia (ablations too) or a baseline's
  int rtc_frozen = 0;      ///< real-time chunking for learned policies (eval --rtc)
};

/// check_agent_name, and that a checkpoint override goes with the learned policy's name;
/// `input` and `checkpoint_input` are the caller's names for the two (collect: --learner,
/// --dagger).
void check_agent(const std::string& name, const AgentOverrides& overrides,
                 const std::string& input = "--agent",
                 const std::string& checkpoint_input = "--checkpoint");

/// A fresh agent for `scene` (which must outlive it). Throws core::InputError naming --agent for
/// an unknown name, or naming the checkpoint when it cannot be read.
std::unique_ptr<eval::Agent> make_agent(const std::string& name, const scene::Scene& scene,
                                        const AgentOverrides& overrides = {});

/// These agents as a roster (engine/eval/agent_roster.h), for the ground station.
eval::AgentRoster roster();

}  // namespace skytopia::server::agents
