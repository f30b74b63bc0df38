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

// A finite number from a query parameter; InputError naming it otherwise.
double query_number(const std::map<std::string, std::string>& q, const std::string& key) {
  const auto it = q.find(key);
  if (it == q.end()) throw core::InputError(key, "missing");
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (it->second.empty() || *end || !std::isfinite(v))
    throw core::InputError(key, "'" + it->second + "' is not a finite number");
  return v;
}

// "?a=1&b=x" as a map (no percent-decoding: the values are ids).
std::map<std::string, std::string> query(const std::string& target) {
  std::map<std::string, std::string> out;
  const size_t q = target.find('?');
  if (q == std::string::npos) return out;
  std::stringstream ss(target.substr(q + 1));
  for (std::string kv; std::getline(ss, kv, '&');) {
    const size_t eq = kv.find('=');
    if (eq != std::string::npos) out[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  return out;
}

}  // namespace

HttpResponse GroundStation::http(const HttpRequest& r) {
  if (r.method != "GET") return json_response(405, error_message("only GET"));
  const std::string path = r.target.substr(0, r.target.find('?'));
  try {
    if (path == "/api/scenes") {
      json out = json::array();
      for (const scene::CatalogueEntry& e : scene::catalogue())
        out.push_back({{"id", e.id},
                       {"family", scene::family_name(e.family)},
                       {"split", scene::split_name(e.split)}});
      return json_response(200, out);
    }
    if (path.rfind("/api/scenes/", 0) == 0) {
      std::stringstream rest(path.substr(std::strlen("/api/scenes/")));
      std::string id, part;
      std::getline(rest, id, '/');
      std::getline(rest, part, '/');
      return scene_route(id, part, r);
    }
    if (path == "/api/agents") {
      json out = json::array();
      for (const eval::AgentInfo& a : options_.agents.agents)
        out.push_back(
            {{"name", a.name}, {"description", a.description}, {"privileged", a.privileged}});
      return json_response(200, out);
    }
    if (path == "/api/config")
      return json_response(200, {{"version", options_.version},
                                 {"default_scene", options_.default_scene},
                                 {"default_agent", options_.default_agent},
                                 {"modes", {"point", "image", "free"}},
                                 {"control_rate_hz", protocol::kControlRateHz},
                                 {"frame_every", options_.frame_every},
                                 {"vehicle", options_.vehicle.empty()
                                                 ? std::string()
                                                 : "dds:" + options_.vehicle + " (domain " +
                                                       std::to_string(options_.dds_domain) + ")"}});
    if (path == "/api/comparisons") {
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
    if (path.rfind("/api/comparisons/", 0) == 0) {
      const std::string cid = path.substr(std::strlen("/api/comparisons/"));
      std::vector<EpisodeRow> rows;
      if (store_ && !cid.empty()) rows = store_->list({.comparison = cid});
      if (rows.empty()) return json_response(404, error_message("no comparison '" + cid + "'"));
      std::reverse(rows.begin(), rows.end());  // the order the agents were asked for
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
    if (path == "/api/episodes") {
      if (!store_) return json_response(200, json::array());
      const auto q = query(r.target);
      EpisodeFilter filter;
      const auto get = [&](const char* k) { return q.count(k) ? q.at(k) : std::string(); };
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
    if (path.rfind("/api/episodes/", 0) == 0 && store_) {
      std::stringstream rest(path.substr(std::strlen("/api/episodes/")));
      std::string id_text, part, step_text;
      std::getline(rest, id_text, '/');
      std::getline(rest, part, '/');
      std::getline(rest, step_text, '/');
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
        return {200, "image/jpeg", "",
                std::make_shared<const std::vector<uint8_t>>(std::move(*jpeg))};
      }
      json steps = json::array();
      for (const StepRow& s : store_->steps(id)) {
        physics::State state;
        state.orientation = Eigen::Quaternionf(s.orientation[0], s.orientation[1], s.orientation[2],
                                               s.orientation[3]);
        const Eigen::Vector2f vh = in_heading_frame(state.heading(), s.velocity[0], s.velocity[1]);
        steps.push_back({s.step, s.position[0], s.position[1], s.position[2], s.velocity[0],
                         s.velocity[1], s.command[0], s.command[1], s.command[2], state.yaw(),
                         vh.x(), vh.y()});
      }
      json out = {{"id", row->id},
                  {"episode", stored_json(row->info.episode_json)},
                  {"agent", row->info.agent},
                  {"mode", row->info.mode},
                  {"state", row->state},
                  {"termination", row->termination},
                  {"result", stored_json(row->result_json)},
                  {"comparison", row->info.comparison},
                  {"steps", steps},
                  {"frame_steps", store_->frame_steps(id)}};
      return json_response(200, out);
    }
  } catch (const core::InputError& e) {
    return json_response(400, error_message(e.what()));
  }
  return json_response(404, error_message("no route " + path));
}

HttpResponse GroundStation::scene_route(const std::string& id, const std::string& part,
                                        const HttpRequest& r) {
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
  std::shared_ptr<LoadedScene> s = scene(id);
  const scene::SceneSpec& spec = s->scene.spec;
  const auto q = query(r.target);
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
        200, {{"blocked", nav::line_blocked(s->grid, a, b)}, {"length", (b - a).norm()}});
  }
  std::lock_guard<std::mutex> lock(s->views);
  if (part == "view") {
    const Eigen::Vector3f p(static_cast<float>(query_number(q, "x")),
                            static_cast<float>(query_number(q, "y")), nav::flight_altitude(spec));
    const float yaw = static_cast<float>(query_number(q, "yaw"));
    if (!spec.bounds.contains(p)) throw core::InputError("x, y", "outside the scene bounds");
    if (!s->view_renderer) {
      s->view_renderer =
          render::make_renderer(render::parse_backend(options_.renderer), options_.render_threads);
      s->view_renderer->set_cloud(s->scene.gaussians, spec.transform);
    }
    const render::Frame view = eval::render_goal_view(*s->view_renderer, {}, p, yaw);
    return {200, "image/jpeg", "",
            std::make_shared<const std::vector<uint8_t>>(
                render::encode_jpeg(view, options_.jpeg_quality))};
  }
  if (!s->map_jpeg) {
    const render::TopDownMap map = render::render_top_down(s->scene, map_options(spec));
    s->map_jpeg = std::make_shared<const std::vector<uint8_t>>(render::encode_jpeg(map.image, 90));
    s->map_json = map_json(spec, map, s->grid, "/api/scenes/" + id + "/map.jpg");
  }
  if (part == "map.jpg") return {200, "image/jpeg", "", s->map_jpeg};
  return {200, "application/json", s->map_json, nullptr};
}

}  // namespace skytopia::server::station
