#include "engine/eval/episode.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"

namespace skytopia::eval {

namespace {

using nlohmann::json;

constexpr int kVersion = 1;

json vec(const Eigen::Vector3f& v) { return json::array({v.x(), v.y(), v.z()}); }

// Start rotation as a quaternion w, x, y, z: a level body turned by `yaw` about world z.
json yaw_quaternion(float yaw) {
  return json::array({std::cos(0.5f * yaw), 0.f, 0.f, std::sin(0.5f * yaw)});
}

json info_json(const Episode& e) {
  json info = {{"geodesic_distance", e.geodesic_distance},
               {"euclidean_distance", e.euclidean_distance},
               {"seed", e.seed}};
  if (const std::optional<Difficulty>& d = e.difficulty) {
    info["ratio"] = d->ratio;
    info["line_blocked"] = d->line_blocked;
    info["angle_over_length"] = d->angle_over_length;
    info["min_clearance"] = d->min_clearance;
  }
  return info;
}

// The difficulty measures of "info", when it has all four.
std::optional<Difficulty> read_difficulty(const core::JsonReader& r, const std::string& source) {
  if (!r.has("info") || !r.at("info").contains("line_blocked")) return std::nullopt;
  Difficulty d;
  d.ratio = static_cast<float>(r.num("info.ratio"));
  const json& blocked = r.at("info")["line_blocked"];
  if (!blocked.is_boolean())
    throw core::InputError(source, "'info.line_blocked' must be a boolean");
  d.line_blocked = blocked.get<bool>();
  d.angle_over_length = static_cast<float>(r.num("info.angle_over_length"));
  d.min_clearance = static_cast<float>(r.num("info.min_clearance"));
  return d;
}

json episode_json(const Episode& e) {
  json path = json::array();
  for (const Eigen::Vector3f& p : e.reference_path) path.push_back(vec(p));
  json subgoals = json::array();
  for (const Subgoal& s : e.subgoals)
    subgoals.push_back({{"position", vec(s.position)}, {"yaw", s.yaw}, {"path_s", s.path_s}});
  return {
      {"episode_id", e.episode_id},
      {"scene_id", e.scene_id},
      {"start_position", vec(e.start_position)},
      {"start_rotation", yaw_quaternion(e.start_yaw)},
      {"start_yaw", e.start_yaw},
      {"goals",
       json::array(
           {{{"position", vec(e.goal_position)}, {"radius", e.goal_radius}, {"yaw", e.goal_yaw}}})},
      {"info", info_json(e)},
      {"reference_path", std::move(path)},
      {"subgoals", std::move(subgoals)},
  };
}

Episode episode_from_json(const json& j, const std::string& source) {
  if (!j.is_object()) throw core::InputError(source, "an episode must be an object");
  const core::JsonReader r(j, source);
  Episode e;
  e.episode_id = r.str("episode_id");
  e.scene_id = r.str("scene_id");
  if (e.scene_id.empty()) throw core::InputError(source, "'scene_id' is empty");
  e.start_position = r.vec3("start_position");
  e.start_yaw = static_cast<float>(r.num("start_yaw"));
  const json& goals = r.at("goals");
  if (!goals.is_array() || goals.empty())
    throw core::InputError(source, "'goals' must be a non-empty array");
  const core::JsonReader g(goals[0], source);
  e.goal_position = g.vec3("position");
  e.goal_radius = static_cast<float>(g.num("radius"));
  if (!(e.goal_radius > 0.f)) throw core::InputError(source, "'goals[0].radius' must be positive");
  e.goal_yaw = g.has("yaw") ? static_cast<float>(g.num("yaw")) : 0.f;
  e.geodesic_distance = static_cast<float>(r.num("info.geodesic_distance"));
  if (!(e.geodesic_distance > 0.f))
    throw core::InputError(source, "'info.geodesic_distance' must be positive");
  e.euclidean_distance = static_cast<float>(r.num("info.euclidean_distance"));
  e.seed = r.has("info") && r.at("info").contains("seed") ? r.count("info.seed") : 0;
  e.difficulty = read_difficulty(r, source);
  if (r.has("reference_path")) {
    const json& path = r.at("reference_path");
    if (!path.is_array()) throw core::InputError(source, "'reference_path' must be an array");
    for (const json& p : path) e.reference_path.push_back(r.to_vec<3>(p, "reference_path[]"));
  }
  if (r.has("subgoals")) {
    const json& subgoals = r.at("subgoals");
    if (!subgoals.is_array()) throw core::InputError(source, "'subgoals' must be an array");
    for (const json& s : subgoals) {
      const core::JsonReader sr(s, source);
      e.subgoals.push_back({sr.vec3("position"), static_cast<float>(sr.num("yaw")),
                            static_cast<float>(sr.num("path_s"))});
    }
  }
  return e;
}

const json& episode_array(const json& j, const std::string& source) {
  if (!j.is_object() || !j.contains("episodes") || !j["episodes"].is_array())
    throw core::InputError(source, "expected an object with an 'episodes' array");
  if (j.contains("version") && j["version"].is_number() && j["version"].get<double>() > kVersion)
    throw core::InputError(source, "version is newer than this build understands");
  return j["episodes"];
}

std::optional<int> catalogue_version(const json& j, const std::string& source) {
  if (!j.contains("catalogue_version")) return std::nullopt;
  const json& v = j["catalogue_version"];
  if (!v.is_number_integer() || v.get<int64_t>() < 1)
    throw core::InputError(source, "'catalogue_version' must be a positive integer");
  return static_cast<int>(v.get<int64_t>());
}

// "<file>: episode <id>" when the episode has a readable id, else its index.
std::string episode_source(const json& e, size_t index, const std::string& source) {
  if (e.is_object() && e.contains("episode_id") && e["episode_id"].is_string())
    return source + ": episode " + e["episode_id"].get<std::string>();
  return source + ": episode #" + std::to_string(index);
}

}  // namespace

EpisodeSet parse_episodes(const std::string& text, const std::string& source) {
  const json j = core::parse_json(text, source);
  EpisodeSet set;
  const json& episodes = episode_array(j, source);
  set.catalogue_version = catalogue_version(j, source);
  for (size_t i = 0; i < episodes.size(); ++i)
    set.episodes.push_back(episode_from_json(episodes[i], episode_source(episodes[i], i, source)));
  return set;
}

EpisodeSet parse_episodes_lenient(const std::string& text, const std::string& source,
                                  std::vector<std::string>* errors) {
  const json j = core::parse_json(text, source);
  EpisodeSet set;
  const json& episodes = episode_array(j, source);
  set.catalogue_version = catalogue_version(j, source);
  for (size_t i = 0; i < episodes.size(); ++i) {
    try {
      set.episodes.push_back(
          episode_from_json(episodes[i], episode_source(episodes[i], i, source)));
    } catch (const core::InputError& e) {
      errors->push_back(e.what());
    }
  }
  return set;
}

std::string format_episode(const Episode& e) { return episode_json(e).dump(); }

Episode parse_episode(const std::string& text, const std::string& source) {
  return episode_from_json(core::parse_json(text, source), source);
}

std::string format_episodes(const EpisodeSet& set) {
  json episodes = json::array();
  for (const Episode& e : set.episodes) episodes.push_back(episode_json(e));
  json j = {{"format", "skytopia-episodes"}, {"version", kVersion}};
  if (set.catalogue_version) j["catalogue_version"] = *set.catalogue_version;
  j["episodes"] = std::move(episodes);
  return j.dump(1) + "\n";
}

EpisodeSet read_episodes(const std::string& path) {
  return parse_episodes(core::read_text_file(path), path);
}

void write_episodes(const EpisodeSet& set, const std::string& path) {
  core::write_text_atomic(path, format_episodes(set));
}

}  // namespace skytopia::eval
