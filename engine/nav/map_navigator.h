// A navigator with a memory: it keeps a map of what its depth views showed (nav::FlightMap),
// plans on it toward the goal with A*, taking what it has not seen as free, and flies the reactive
// rule (nav::reactive_command) toward a point a little way along that plan. Where the plan runs
// into a wall it has not seen yet, it sees it, marks it and plans again, so it finds its way
// around walls that a memoryless rule stays stuck behind.
//
//   nav::MapNavigator navigator;                            // one per flight: reset() between
//   physics::Command c = navigator.command(view, observation);  // view: any frame with depth
//   const nav::FlightMap* seen = navigator.map();            // null until the first point goal
//   std::optional<render::Frame> picture = navigator.picture();  // the map, track and plan
//
//   nav::MapAgent agent;   // eval, serve and compare know it as "map-depth": the true depth
//
// It plans with the widest margin from seen surfaces that finds a path, narrowing it in turn
// (`inflations`). When none does, the map must be wrong, since every goal is reachable, and it
// is forgotten.
//
// It reads only the observation's state: in point-goal mode the body-frame goal vector and the
// attitude give its position relative to the goal, so its map is anchored at the goal (a GPS-like
// fix, not the vehicle's privileged state). Without a point goal it has no position and flies the
// memoryless rule.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "engine/eval/agent.h"
#include "engine/nav/flight_map.h"
#include "engine/nav/planner.h"
#include "engine/nav/reactive_agent.h"

namespace skytopia::nav {

struct MapOptions {
  ReactiveOptions reactive;
  FlightMapOptions map;
  float extent_margin = 12.f;  ///< m of map beyond the start's distance to the goal
  /// m kept from seen surfaces, tried in turn until one finds a path
  std::array<float, 3> inflations = {0.35f, 0.2f, 0.1f};
  float lookahead = 1.5f;   ///< m along the plan to the point the rule flies at
  float known_free = 0.2f;  ///< m around the drone, and around the goal, known to be free
  float escape = 1.f;       ///< m searched for a way out when the drone is inside the margin
};

class MapNavigator {
 public:
  explicit MapNavigator(MapOptions options = {}) : options_(options) {}
  /// Forgets the map and the plan, for the next flight.
  void reset();
  /// The command for `obs` on the depth plane of `view` (the true depth, or a predicted one).
  physics::Command command(const render::Frame& view, const eval::Observation& obs);
  /// Adds the obstacle points of a view (nav::obstacle_points) to the map and returns where to
  /// fly: the level body-frame vector (x forward, y left, m) to the point `lookahead` along the
  /// plan. nullopt without a point goal, as there is then no position to map from. command() is
  /// the reactive rule toward it.
  std::optional<Eigen::Vector2f> aim(const std::vector<Eigen::Vector2f>& points,
                                     const eval::Observation& obs);
  /// The map so far, in the goal-centred world frame; null before the first point-goal query.
  const FlightMap* map() const { return map_ ? &*map_ : nullptr; }
  /// The last plan, from the drone to the goal (nullopt when none was found).
  const std::optional<Path>& plan() const { return plan_; }
  /// Where the drone was at each point-goal query, in the map's frame.
  const std::vector<Eigen::Vector2f>& track() const { return track_; }
  /// The map, the track and the plan as nav::map_picture draws them; nullopt without a map.
  std::optional<render::Frame> picture() const;

 private:
  Eigen::Vector2f target(const Eigen::Vector2f& position);

  MapOptions options_;
  std::optional<FlightMap> map_;
  std::optional<Path> plan_;
  std::vector<Eigen::Vector2f> track_;
};

/// The attitude quaternion of the observation's state (w, x, y, z at 9..12), normalised.
Eigen::Quaternionf observed_attitude(const eval::Observation& obs);
/// The observation's goal vector (state 6..8, body frame) turned into the world's axes.
Eigen::Vector3f observed_goal_in_world(const eval::Observation& obs);

/// The point `distance` along `path` (its end when it is shorter).
Eigen::Vector2f point_along(const Path& path, float distance);

class MapAgent : public eval::Agent {
 public:
  explicit MapAgent(MapOptions options = {}) : navigator_(options) {}
  std::string name() const override { return "map-depth"; }
  bool uses_depth() const override { return true; }
  bool uses_seed() const override { return false; }
  void reset(const eval::Episode&, eval::GoalMode, uint64_t) override { navigator_.reset(); }
  /// A chunk of eval::kChunkSize equal commands, from the view's true depth and the state.
  std::vector<physics::Command> act(const eval::Observation& observation) override;
  std::optional<render::Frame> picture() const override { return navigator_.picture(); }
  const MapNavigator& navigator() const { return navigator_; }

 private:
  MapNavigator navigator_;
};

}  // namespace skytopia::nav
