#include "server/station/flight_request.h"

#include "engine/core/error.h"
#include "engine/core/json_reader.h"

namespace skytopia::server::station {

namespace {

using nlohmann::json;

// A request's 3-vector; InputError naming the field unless it is three finite numbers.
Eigen::Vector3f read_point(const json& j, const std::string& field) {
  if (!j.contains(field)) throw core::InputError(field, "missing");
  return core::JsonReader(j, field).to_vec<3>(j[field], field);
}

}  // namespace

FlightRequest read_flight(const json& j, const std::string& op) {
  const core::JsonReader r(j, op);
  FlightRequest req;
  if (j.contains("scene")) req.scene = r.str("scene");
  if (j.contains("agent")) req.agent = r.str("agent");
  if (j.contains("mode")) req.mode = r.str("mode");
  const bool from = op == "compare" && j.contains("from");
  if (from && !j.contains("mode")) req.mode = "";  // the recorded episode's
  if (!from) req.goal = read_point(j, "goal");
  if (j.contains("goal_yaw") && !j["goal_yaw"].is_null())
    req.goal_yaw = static_cast<float>(r.num("goal_yaw"));
  if (j.contains("start") && !j["start"].is_null()) req.start = read_point(j, "start");
  if (j.contains("start_yaw")) req.start_yaw = static_cast<float>(r.num("start_yaw"));
  if (j.contains("seed")) req.seed = r.count("seed");
  if (j.contains("speed")) req.speed = r.num("speed");
  return req;
}

CompareRequest read_comparison(const json& j) {
  CompareRequest c;
  c.flight = read_flight(j, "compare");
  if (j.contains("from"))
    c.from = static_cast<int64_t>(core::JsonReader(j, "compare").count("from"));
  if (!j.contains("agents") || !j["agents"].is_array())
    throw core::InputError("agents", "missing: a list of agent names");
  for (const json& a : j["agents"]) {
    if (!a.is_string()) throw core::InputError("agents", "must be agent names");
    c.agents.push_back(a.get<std::string>());
  }
  return c;
}

}  // namespace skytopia::server::station
