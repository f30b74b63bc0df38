#include "server/agents/agents.h"

#include <algorithm>
#include <filesystem>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"
#include "engine/eval/goal_follower.h"
#include "engine/nav/expert_agent.h"
#include "engine/nav/map_navigator.h"
#include "engine/nav/reactive_agent.h"
#include "policy/baselines/baselines.h"
#include "policy/checkpoint_meta.h"
#include "policy/config.h"
#include "policy/guided_agent.h"
#include "policy/mono_depth_agent.h"

namespace skytopia::server::agents {
namespace fs = std::filesystem;
namespace {

constexpr const char* kPolicyAgent = "skytopia";
constexpr const char* kMonoAgent = "reactive-mono";   // its --checkpoint is a depth-net file
constexpr const char* kMonoMapAgent = "map-mono";     // and so is this one's
constexpr const char* kGuidedAgent = "skytopia-map";  // its --checkpoint is a Skytopia policy's
constexpr const char* kGuidedPilot = "skytopia-subgoal-reactive";  // what it flies by default
constexpr const char* kGuidedFollower = "goal-follower-map";       // skytopia-map's control

bool is_mono(const std::string& name) { return name == kMonoAgent || name == kMonoMapAgent; }

fs::path bundled_depth_net() {
  return fs::path(SKYTOPIA_ASSETS_DIR) / "depth" / (std::string(kMonoAgent) + ".pt");
}

fs::path bundled_pilot() {
  return fs::path(SKYTOPIA_ASSETS_DIR) / "policy" / (std::string(kGuidedPilot) + ".pt");
}

// Whether `name` is a learned method's (Skytopia or a baseline), which can fly any checkpoint of
// it.
bool is_method(const std::string& name) {
  for (const char* m : policy::kMethods)
    if (name == m) return true;
  return false;
}

// assets/policy/NAME.pt, each described by the "description" of its sidecar NAME.json.
std::vector<AgentInfo> installed_policies() {
  std::vector<AgentInfo> out;
  const fs::path dir = fs::path(SKYTOPIA_ASSETS_DIR) / "policy";
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() != ".pt") continue;
    AgentInfo a{.name = e.path().stem().string(), .checkpoint = e.path().string()};
    a.description = "learned policy " + a.name;
    fs::path sidecar = e.path();
    sidecar.replace_extension(".json");
    try {
      if (std::optional<std::string> d =
              policy::sidecar_description(core::read_text_file(sidecar), sidecar))
        a.description = *d;
    } catch (const core::InputError&) {
      // A missing or broken sidecar only loses the description.
    }
    out.push_back(a);
  }
  std::sort(out.begin(), out.end(), [](const AgentInfo& a, const AgentInfo& b) {
    return (a.name != kPolicyAgent) < (b.name != kPolicyAgent) ||
           ((a.name != kPolicyAgent) == (b.name != kPolicyAgent) && a.name < b.name);
  });
  return out;
}

}  // namespace

const std::vector<AgentInfo>& list() {
  static const std::vector<AgentInfo> all = [] {
    std::vector<AgentInfo> a = installed_policies();
    const bool bundled = !a.empty() && a.front().name == kPolicyAgent;
    std::vector<AgentInfo> builtin = {
        {"expert", "the privileged A* expert: true state and map, the demonstrations' pilot", true},
        {"goal-follower", "turns to the goal vector and flies straight at it (no map, no images)",
         false},
        {"reactive-depth",
         "flies through the free space its view's true depth shows toward the goal vector (no "
         "map, no memory; the depth is a privileged sensor)",
         true},
        {"map-depth",
         "maps what its view's true depth shows and plans around it toward the point goal "
         "(the depth is a privileged sensor)",
         true},
    };
    if (fs::is_regular_file(bundled_depth_net())) {
      builtin.push_back({kMonoAgent,
                         "flies the reactive rule on the depth a learned network sees in its "
                         "camera view (no map, no memory, no privileged input)",
                         false, bundled_depth_net().string()});
      builtin.push_back({kMonoMapAgent,
                         "maps the depth a learned network sees in its camera view and plans "
                         "around it toward the point goal (no privileged input)",
                         false, bundled_depth_net().string()});
      builtin.push_back({kGuidedFollower,
                         "the goal follower flying toward the points map-mono's planner picks "
                         "on its map: skytopia-map's pilot without eyes of its own",
                         false, bundled_depth_net().string()});
      if (fs::is_regular_file(bundled_pilot()))
        builtin.push_back({kGuidedAgent,
                           "a Skytopia policy trained to follow a path, flying toward the points "
                           "map-mono's planner picks on its map (no privileged input)",
                           false, bundled_pilot().string()});
    }
    // The bundled policy first, as the default; other learned policies after the built-ins.
    a.insert(a.begin() + (bundled ? 1 : 0), builtin.begin(), builtin.end());
    return a;
  }();
  return all;
}

std::vector<std::string> names() {
  std::vector<std::string> names;
  for (const AgentInfo& a : list()) names.push_back(a.name);
  return names;
}

std::string default_agent() { return list().front().name; }

void check_agent_name(const std::string& name, const std::string& input) {
  for (const std::string& n : names())
    if (n == name) return;
  const bool flag = input.rfind("--", 0) == 0;
  if (is_mono(name))
    throw core::InputError(
        input, "'" + name + "' has no depth net: " + bundled_depth_net().string() + " is missing" +
                   (flag ? "; pass --checkpoint FILE from train-depth" : ""));
  if (name == kGuidedFollower)
    throw core::InputError(
        input, "'" + name + "' has no depth net: " + bundled_depth_net().string() + " is missing");
  if (name == kGuidedAgent)
    throw core::InputError(input, "'" + name + "' needs " + bundled_depth_net().string() + " and " +
                                      bundled_pilot().string() + ", and one is missing");
  if (is_method(name))
    throw core::InputError(input, "'" + name + "' has no checkpoint: " + SKYTOPIA_ASSETS_DIR +
                                      "/policy/" + name + ".pt is missing" +
                                      (flag ? "; pass --checkpoint RUN/deployed.pt" : ""));
  std::string known;
  for (const std::string& n : names()) known += (known.empty() ? "" : ", ") + n;
  throw core::InputError(input, "unknown agent '" + name + "' (known: " + known + ")");
}

void check_agent(const std::string& name, const AgentOverrides& overrides, const std::string& input,
                 const std::string& checkpoint_input) {
  if (overrides.checkpoint.empty()) return check_agent_name(name, input);
  if (!is_mono(name) && !is_method(name) && name != kGuidedAgent) {
    std::string methods;
    for (const char* m : policy::kMethods) methods += std::string(methods.empty() ? "" : ", ") + m;
    methods += std::string(", ") + kMonoAgent + " and " + kMonoMapAgent + " with a depth net, " +
               kGuidedAgent + " with a Skytopia policy";
    throw core::InputError(checkpoint_input, "only learned policies (" + input + " " + methods +
                                                 ") take a checkpoint, not '" + name + "'");
  }
}

std::unique_ptr<eval::Agent> make_agent(const std::string& name, const scene::Scene& scene,
                                        const AgentOverrides& overrides) {
  check_agent(name, overrides);
  if (is_mono(name))
    return std::make_unique<policy::MonoDepthAgent>(
        overrides.checkpoint.empty() ? bundled_depth_net().string() : overrides.checkpoint,
        name == kMonoMapAgent);
  if (name == kGuidedAgent) {  // named as the agent, or with --checkpoint as its pilot's run
    const bool bundled = overrides.checkpoint.empty();
    return std::make_unique<policy::GuidedAgent>(
        bundled_depth_net().string(),
        policy::baselines::make_learned_agent(
            {.checkpoint = bundled ? bundled_pilot().string() : overrides.checkpoint,
             .rtc_frozen = overrides.rtc_frozen,
             .method = kPolicyAgent}),
        bundled ? kGuidedAgent : "");
  }
  if (!overrides.checkpoint.empty()) {
    return policy::baselines::make_learned_agent(
        {.checkpoint = overrides.checkpoint, .rtc_frozen = overrides.rtc_frozen, .method = name});
  }
  if (name == "expert") return std::make_unique<nav::ExpertAgent>(&scene.sdf);
  if (name == kGuidedFollower)
    return std::make_unique<policy::GuidedAgent>(bundled_depth_net().string(),
                                                 std::make_unique<eval::GoalFollowerAgent>());
  if (name == "goal-follower") return std::make_unique<eval::GoalFollowerAgent>();
  if (name == "reactive-depth") return std::make_unique<nav::ReactiveAgent>();
  if (name == "map-depth") return std::make_unique<nav::MapAgent>();
  for (const AgentInfo& a : list())
    if (a.name == name)
      return policy::baselines::make_learned_agent(
          {.checkpoint = a.checkpoint, .rtc_frozen = overrides.rtc_frozen});
  throw core::InternalError("agent '" + name + "' is listed but cannot be made");
}

eval::AgentRoster roster() {
  return {.agents = list(),
          .check = [](const std::string& name,
                      const std::string& input) { check_agent_name(name, input); },
          .make = [](const std::string& name,
                     const scene::Scene& scene) { return make_agent(name, scene); }};
}

}  // namespace skytopia::server::agents
