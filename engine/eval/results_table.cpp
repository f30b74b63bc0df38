#include "engine/eval/results_table.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"

namespace skytopia::eval {

namespace {

using nlohmann::json;

struct Column {
  const char* name;
  const char* header;  // with the paper's arrow
  double Summary::*field;
  int decimals;
};
constexpr Column kColumns[] = {
    {"ne", "NE↓", &Summary::ne, 2},    {"os", "OS↑", &Summary::os, 1},
    {"sr", "SR↑", &Summary::sr, 1},    {"spl", "SPL↑", &Summary::spl, 3},
    {"cr", "CR↓", &Summary::cr, 1},    {"ob", "OB↓", &Summary::ob, 1},
    {"tts", "TTS↓", &Summary::tts, 1}, {"dfc", "DFC↑", &Summary::dfc, 1},
    {"ttc", "TTC↑", &Summary::ttc, 1},
};
constexpr GoalMode kModes[] = {GoalMode::kPoint, GoalMode::kImage, GoalMode::kFree};

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

std::vector<TableRow> aggregate(std::span<const EpisodeResult> results) {
  std::vector<std::string> agents;
  // agent -> mode -> seed -> outcomes
  std::map<std::string, std::map<int, std::map<uint64_t, std::vector<EpisodeOutcome>>>> groups;
  for (const EpisodeResult& r : results) {
    if (!groups.count(r.agent)) agents.push_back(r.agent);
    groups[r.agent][static_cast<int>(r.mode)][r.seed].push_back(r.outcome);
  }
  std::vector<TableRow> rows;
  for (const std::string& agent : agents)
    for (GoalMode mode : kModes) {
      const auto it = groups[agent].find(static_cast<int>(mode));
      if (it == groups[agent].end()) continue;
      std::vector<Summary> per_seed;
      for (const auto& [seed, outcomes] : it->second) per_seed.push_back(summarize(outcomes));
      rows.push_back({agent, mode, mean_and_std(per_seed)});
    }
  return rows;
}

std::string format_markdown(std::span<const TableRow> rows) {
  std::vector<GoalMode> modes;
  for (GoalMode m : kModes)
    for (const TableRow& r : rows)
      if (r.mode == m) {
        modes.push_back(m);
        break;
      }
  std::string out = "| Agent |";
  std::string rule = "| --- |";
  for (GoalMode m : modes)
    for (const Column& c : kColumns) {
      out += " " + std::string(goal_mode_name(m)) + " " + c.header + " |";
      rule += " ---: |";
    }
  out += "\n" + rule + "\n";
  std::vector<std::string> agents;
  for (const TableRow& r : rows)
    if (agents.empty() || agents.back() != r.agent) agents.push_back(r.agent);
  for (const std::string& agent : agents) {
    out += "| " + agent + " |";
    for (GoalMode m : modes) {
      const TableRow* row = nullptr;
      for (const TableRow& r : rows)
        if (r.agent == agent && r.mode == m) row = &r;
      for (const Column& c : kColumns) {
        if (!row) {
          out += " |";
          continue;
        }
        out += " " + fixed(row->stats.mean.*c.field, c.decimals) + " ± " +
               fixed(row->stats.std.*c.field, c.decimals) + " |";
      }
    }
    out += "\n";
  }
  return out;
}

std::string format_csv(std::span<const TableRow> rows) {
  std::string out = "agent,mode,seeds,episodes";
  for (const Column& c : kColumns) out += std::string(",") + c.name + "_mean," + c.name + "_std";
  out += "\n";
  for (const TableRow& r : rows) {
    out += r.agent + "," + std::string(goal_mode_name(r.mode)) + "," +
           std::to_string(r.stats.seeds) + "," + std::to_string(r.stats.mean.episodes);
    for (const Column& c : kColumns)
      out += "," + fixed(r.stats.mean.*c.field, 6) + "," + fixed(r.stats.std.*c.field, 6);
    out += "\n";
  }
  return out;
}

std::string format_table_json(std::span<const TableRow> rows) {
  json out = json::array();
  for (const TableRow& r : rows) {
    json mean = json::object(), std = json::object();
    for (const Column& c : kColumns) {
      mean[c.name] = number_or_null(r.stats.mean.*c.field);
      std[c.name] = number_or_null(r.stats.std.*c.field);
    }
    out.push_back({{"agent", r.agent},
                   {"mode", goal_mode_name(r.mode)},
                   {"seeds", r.stats.seeds},
                   {"episodes", r.stats.mean.episodes},
                   {"mean", mean},
                   {"std", std}});
  }
  return json({{"rows", out}}).dump(2) + "\n";
}

std::string format_episode_result(const EpisodeResult& r) {
  json trajectory = json::array();
  for (const Eigen::Vector3f& p : r.trajectory) trajectory.push_back({p.x(), p.y(), p.z()});
  const EpisodeOutcome& o = r.outcome;
  const json j = {{"episode_id", r.episode_id},
                  {"scene_id", r.scene_id},
                  {"agent", r.agent},
                  {"mode", goal_mode_name(r.mode)},
                  {"seed", r.seed},
                  {"termination", termination_name(o.termination)},
                  {"steps", o.steps},
                  {"queries", r.queries},
                  {"metrics",
                   {{"ne", o.final_distance},
                    {"min_distance", o.min_distance},
                    {"success", o.termination == Termination::kSuccess},
                    {"oracle_success", oracle_success(o)},
                    {"spl", spl_term(o)},
                    {"path_length", o.path_length},
                    {"geodesic_distance", o.geodesic},
                    {"contact_free_distance", o.path_length},
                    {"time_to_contact", number_or_null(time_to_contact(o))}}},
                  {"trajectory", trajectory}};
  return j.dump() + "\n";
}

EpisodeResult parse_episode_result(const std::string& text, const std::string& source) {
  const json j = core::parse_json(text, source);
  const core::JsonReader r(j, source);
  EpisodeResult out;
  out.episode_id = r.str("episode_id");
  out.scene_id = r.str("scene_id");
  out.agent = r.str("agent");
  const auto mode = parse_goal_mode(r.str("mode"));
  if (!mode) throw core::InputError(source, "'mode' must be point, image or free");
  out.mode = *mode;
  out.seed = r.count("seed");
  const std::string t = r.str("termination");
  bool known = false;
  for (Termination k : {Termination::kSuccess, Termination::kCollision, Termination::kOutOfBounds,
                        Termination::kTimeout, Termination::kStopped})
    if (t == termination_name(k)) out.outcome.termination = k, known = true;
  if (!known) throw core::InputError(source, "unknown 'termination' " + t);
  out.outcome.steps = static_cast<int>(r.count("steps"));
  out.queries = static_cast<int>(r.count("queries"));
  out.outcome.final_distance = static_cast<float>(r.num("metrics.ne"));
  out.outcome.min_distance = static_cast<float>(r.num("metrics.min_distance"));
  out.outcome.path_length = static_cast<float>(r.num("metrics.path_length"));
  out.outcome.geodesic = static_cast<float>(r.num("metrics.geodesic_distance"));
  const json& trajectory = r.at("trajectory");
  if (!trajectory.is_array()) throw core::InputError(source, "'trajectory' must be an array");
  for (const json& p : trajectory) out.trajectory.push_back(r.to_vec<3>(p, "trajectory[]"));
  return out;
}

}  // namespace skytopia::eval
