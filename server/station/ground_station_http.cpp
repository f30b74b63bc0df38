// The ground station's REST routes (GroundStation::http): config, scenes with their maps and
// renders, agents, recorded episodes with their steps, comparisons. Flights and the WebSocket side
// are in ground_station.cpp.
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"
#include "engine/eval/episode_runner.h"
#include "engine/eval/results_table.h"
#include "engine/nav/difficulty.h"
#include "engine/nav/episode_plan.h"
#include "engine/render/image_io.h"
#include "engine/render/renderer.h"
#include "engine/render/top_down_map.h"
#include "engine/scene/catalogue.h"
#include "server/station/ground_station.h"
#include "server/station/ground_station_parts.h"
#include "server/station/protocol_constants.h"
#include "server/station/scene_assets.h"

namespace skytopia::server::station {
namespace {

using nlohmann::json;
using station::error_message;
using station::in_heading_frame;

// A stored JSON text as a value: null while it is still empty (an episode in flight has no
// result yet), never nlohmann's "discarded", which would dump as invalid JSON.
json stored_json(const std::string& text) {
  json j = json::parse(text, nullptr, false);
  return j.is_discarded() ? json(nullptr) : j;
}

HttpResponse json_response(int status, const json& body) {
  return {status, "application/json", body.dump(), nullptr};
}

// Recorded steps as the positional arrays of PROTOCOL.md: step, x, y, z, vx, vy, the command
// (vx, vy, yaw rate), yaw, and the velocity in the heading frame (forward, left).
json steps_json(const std::vector<StepRow>& rows) {
  json steps = json::array();
  for (const StepRow& s : rows) {
    physics::State state;
    state.orientation =
        Eigen::Quaternionf(s.orientation[0], s.orientation[1], s.orientation[2], s.orientation[3]);
    const Eigen::Vector2f vh = in_heading_frame(state.heading(), s.velocity[0], s.velocity[1]);
    steps.push_back({s.step, s.position[0], s.position[1], s.position[2], s.velocity[0],
                     s.velocity[1], s.command[0], s.command[1], s.command[2], state.yaw(), vh.x(),
                     vh.y()});
  }
  return steps;
}

}  // namespace

HttpResponse GroundStation::http(const HttpRequest& r) {
  if (r.method != "GET") return json_response(405, error_message("only GET"));
  // Exact paths, and prefixes ending in '/' whose handler gets the rest of the path.
  using Handler = HttpResponse (GroundStation::*)(const std::string& rest, const HttpRequest&);
  static const std::pair<std::string_view, Handler> kRoutes[] = {
      {"/api/config", &GroundStation::config_route},
      {"/api/agents", &GroundStation::agents_route},
      {"/api/scenes", &GroundStation::scenes_route},
      {"/api/scenes/", &GroundStation::scene_route},
      {"/api/comparisons", &GroundStation::comparisons_route},
      {"/api/comparisons/", &GroundStation::comparison_route},
      {"/api/episodes", &GroundStation::episodes_route},
      {"/api/episodes/", &GroundStation::episode_route},
  };
  const std::string path = r.path();
  try {
    for (const auto& [route, handle] : kRoutes) {
      const bool prefix = route.back() == '/';
      if (prefix ? path.rfind(route, 0) == 0 : path == route)
        return (this->*handle)(prefix ? path.substr(route.size()) : "", r);
    }
  } catch (const core::InputError& e) {
    return json_response(400, error_message(e.what()));
  }
  return json_response(404, error_message("no route " + path));
}

HttpResponse GroundStation::config_route(const std::string&, const HttpRequest&) {
  return json_response(
      200, {{"version", options_.version},
            {"default_scene", options_.default_scene},
            {"default_agent", options_.default_agent},
            {"modes", {"point", "image", "free"}},
            {"control_rate_hz", protocol::kControlRateHz},
            {"frame_every", options_.frame_every},
            {"vehicle", options_.vehicle.empty() ? std::string()
                                                 : "dds:" + options_.vehicle + " (domain " +
                                                       std::to_string(options_.dds_domain) + ")"}});
}

HttpResponse GroundStation::agents_route(const std::string&, const HttpRequest&) {
  json out = json::array();
  for (const eval::AgentInfo& a : options_.agents.agents)
    out.push_back({{"name", a.name}, {"description", a.description}, {"privileged", a.privileged}});
  return json_response(200, out);
}

HttpResponse GroundStation::scenes_route(const std::string&, const HttpRequest&) {
  json out = json::array();
  for (const scene::CatalogueEntry& e : scene::catalogue())
    out.push_back({{"id", e.id},
                   {"family", scene::family_name(e.family)},
                   {"split", scene::split_name(e.split)}});
  return json_response(200, out);
}

HttpResponse GroundStation::comparisons_route(const std::string&, const HttpRequest&) {
  json out = json::array();
  if (store_)
    for (const ComparisonRow& c : store_->comparisons())
      out.push_back({{"comparison", c.comparison},
                     {"scene", c.scene_id},
                     {"mode", c.mode},
                     {"agents", c.agents},
                     {"started_at", c.started_at}});
  return json_response(200, out);
}

// /api/comparisons/ID: the comparison's runs, in the order the agents were asked for.
HttpResponse GroundStation::comparison_route(const std::string& cid, const HttpRequest&) {
  std::vector<EpisodeRow> rows;
  if (store_ && !cid.empty()) rows = store_->list({.comparison = cid});
  if (rows.empty()) return json_response(404, error_message("no comparison '" + cid + "'"));
  std::reverse(rows.begin(), rows.end());
  json runs = json::array();
  for (const EpisodeRow& e : rows)
    runs.push_back({{"id", e.id},
                    {"agent", e.info.agent},
                    {"state", e.state},
                    {"termination", e.termination},
                    {"result", stored_json(e.result_json)}});
  return json_response(200, {{"comparison", cid},
                             {"scene", rows[0].info.scene_id},
                             {"mode", rows[0].info.mode},
                             {"episode", stored_json(rows[0].info.episode_json)},
                             {"runs", runs}});
}

// /api/episodes?scene=&agent=&mode=&termination=&comparison=: the recorded episodes, newest first.
HttpResponse GroundStation::episodes_route(const std::string&, const HttpRequest& r) {
  if (!store_) return json_response(200, json::array());
  const std::map<std::string, std::string> q = r.query();
  const auto get = [&](const char* k) { return q.count(k) ? q.at(k) : std::string(); };
  EpisodeFilter filter;
  filter.scene = get("scene"), filter.agent = get("agent"), filter.mode = get("mode");
  filter.termination = get("termination"), filter.comparison = get("comparison");
  json out = json::array();
  for (const EpisodeRow& e : store_->list(filter))
    out.push_back({{"id", e.id},
                   {"episode_id", e.info.episode_id},
                   {"scene", e.info.scene_id},
                   {"agent", e.info.agent},
                   {"mode", e.info.mode},
                   {"state", e.state},
                   {"termination", e.termination},
                   {"steps", e.steps},
                   {"frames", e.frames},
                   {"started_at", e.started_at},
                   {"comparison", e.info.comparison}});
  return json_response(200, out);
}

// /api/episodes/ID (the episode with its steps), /api/episodes/ID/frames/STEP (a JPEG) and
// /api/episodes/ID/mcap (the recording as an MCAP file, for Foxglove).
HttpResponse GroundStation::episode_route(const std::string& rest, const HttpRequest&) {
  if (!store_) return json_response(404, error_message("no route /api/episodes/" + rest));
  std::stringstream parts(rest);
  std::string id_text, part, step_text;
  std::getline(parts, id_text, '/');
  std::getline(parts, part, '/');
  std::getline(parts, step_text, '/');
  char* end = nullptr;
  const long long id = std::strtoll(id_text.c_str(), &end, 10);
  if (id_text.empty() || *end) return json_response(400, error_message("bad episode id"));
  const std::optional<EpisodeRow> row = store_->episode(id);
  if (!row) return json_response(404, error_message("no episode " + id_text));
  if (part == "frames") {
    const long step = std::strtol(step_text.c_str(), &end, 10);
    if (step_text.empty() || *end) return json_response(400, error_message("bad step"));
    std::optional<std::vector<uint8_t>> jpeg = store_->frame(id, static_cast<int>(step));
    if (!jpeg) return json_response(404, error_message("no frame at step " + step_text));
    return {200, "image/jpeg", "", std::make_shared<const std::vector<uint8_t>>(std::move(*jpeg))};
  }
  if (part == "mcap") {
    if (!options_.episode_mcap || !step_text.empty())
      return json_response(404, error_message("no route /api/episodes/" + rest));
    return {200, "application/octet-stream", "",
            std::make_shared<const std::vector<uint8_t>>(options_.episode_mcap(*store_, id))};
  }
  return json_response(200, {{"id", row->id},
                             {"episode", stored_json(row->info.episode_json)},
                             {"agent", row->info.agent},
                             {"mode", row->info.mode},
                             {"state", row->state},
                             {"termination", row->termination},
                             {"result", stored_json(row->result_json)},
                             {"comparison", row->info.comparison},
                             {"steps", steps_json(store_->steps(id))},
                             {"frame_steps", store_->frame_steps(id)}});
}

// /api/scenes/ID/map, map.jpg, points, view and line.
HttpResponse GroundStation::scene_route(const std::string& rest, const HttpRequest& r) {
  std::stringstream parts(rest);
  std::string id, part;
  std::getline(parts, id, '/');
  std::getline(parts, part, '/');
  const scene::CatalogueEntry* entry = scene::find_scene(id);
  if (!entry) return json_response(404, error_message("no scene '" + id + "'"));
  if (part != "map" && part != "map.jpg" && part != "points" && part != "view" && part != "line")
    return json_response(404, error_message("no route /api/scenes/" + id + "/" + part));
  if (!is_operator(r.token) && !ready(*entry))
    return json_response(403, error_message("scene '" + id +
                                            "' is not generated yet, and generating a scene is an "
                                            "operator action (the operator URL of serve, or "
                                            "`skytopia scene generate " +
                                            id + "`)"));
  if (part == "view" && !view_allowed(r))
    return json_response(429, error_message("too many goal views at once: try again shortly"));
  std::shared_ptr<nav::CachedScene> s = scene(id);
  const scene::SceneSpec& spec = s->scene.spec;
  const std::map<std::string, std::string> q = r.query();
  if (part == "points") {
    size_t max = 30000;
    if (q.count("max")) {
      const double n = query_number(q, "max");
      if (n < 1 || n > 200000) throw core::InputError("max", "must be 1..200000");
      max = static_cast<size_t>(n);
    }
    const std::vector<float> points = decimated_points(s->scene, max);
    const auto* bytes = reinterpret_cast<const uint8_t*>(points.data());
    return {200, "application/octet-stream", "",
            std::make_shared<const std::vector<uint8_t>>(bytes, bytes + 4 * points.size())};
  }
  if (part == "line") {
    const auto number = [&](const char* k) { return static_cast<float>(query_number(q, k)); };
    const Eigen::Vector2f a(number("x0"), number("y0")), b(number("x1"), number("y1"));
    for (const Eigen::Vector2f& p : {a, b})
      if (!spec.bounds.contains({p.x(), p.y(), nav::flight_altitude(spec)}))
        throw core::InputError("x0, y0, x1, y1", "outside the scene bounds");
    return json_response(
        200, {{"blocked", nav::line_blocked(s->grid(), a, b)}, {"length", (b - a).norm()}});
  }
  SceneViews& v = views(id);
  std::lock_guard<std::mutex> lock(v.lock);
  if (part == "view") {
    const Eigen::Vector3f p(static_cast<float>(query_number(q, "x")),
                            static_cast<float>(query_number(q, "y")), nav::flight_altitude(spec));
    const float yaw = static_cast<float>(query_number(q, "yaw"));
    if (!spec.bounds.contains(p)) throw core::InputError("x, y", "outside the scene bounds");
    if (!v.view_renderer) {
      v.view_renderer =
          render::make_renderer(render::parse_backend(options_.renderer), options_.render_threads);
      v.view_renderer->set_cloud(s->scene.gaussians, spec.transform);
    }
    const render::Frame view = eval::render_goal_view(*v.view_renderer, {}, p, yaw);
    return {200, "image/jpeg", "",
            std::make_shared<const std::vector<uint8_t>>(
                render::encode_jpeg(view, options_.jpeg_quality))};
  }
  if (!v.map_jpeg) {
    const render::TopDownMap map = render::render_top_down(s->scene, map_options(spec));
    v.map_jpeg = std::make_shared<const std::vector<uint8_t>>(render::encode_jpeg(map.image, 90));
    v.map_json = map_json(spec, map, s->grid(), "/api/scenes/" + id + "/map.jpg");
  }
  if (part == "map.jpg") return {200, "image/jpeg", "", v.map_jpeg};
  return {200, "application/json", v.map_json, nullptr};
}

}  // namespace skytopia::server::station
