// What a client may ask the ground station to fly, and reading it from a WebSocket message.
//
//   const nlohmann::json j = nlohmann::json::parse(R"({"op":"fly","goal":[3,1,1],"speed":2})");
//   station::FlightRequest r = station::read_flight(j, "fly");   // defaults for what is absent
//   station::CompareRequest c = station::read_comparison(j2);     // the fields of fly, and agents
//
// Reading checks only the types and that numbers are finite: a field of the wrong type throws
// core::InputError naming it. What the values mean (a scene that exists, a goal inside its
// bounds, a speed in range) GroundStation::fly and compare check.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace skytopia::server::station {

struct FlightRequest {
  std::string scene = "indoor-01";
  std::string agent = "expert";
  std::string mode = "point";
  Eigen::Vector3f goal = Eigen::Vector3f::Zero();  ///< z is ignored: flights use the band's middle
  std::optional<float> goal_yaw;                   ///< heading of the goal view; none: the path's
  std::optional<Eigen::Vector3f> start;            ///< none: a random free start
  float start_yaw = 0.f;
  uint64_t seed = 0;
  double speed = 1.0;  ///< times real time; 0 runs as fast as possible
};

struct CompareRequest {
  FlightRequest flight;             ///< its `agent` is ignored
  std::vector<std::string> agents;  ///< 2..protocol::kMaxCompareAgents, flown in this order
  std::optional<int64_t> from;      ///< a recorded episode to fly again instead of planning one
};

/// The flight of a fly or compare message (`op` names it in errors). A compare with "from" has
/// no goal, and its mode defaults to the recorded episode's ("").
FlightRequest read_flight(const nlohmann::json& message, const std::string& op);
/// A compare message: the flight, "agents" (names) and the optional "from".
CompareRequest read_comparison(const nlohmann::json& message);

}  // namespace skytopia::server::station
