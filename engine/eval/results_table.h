// Evaluation results on disk: one JSON per episode, and the aggregate table of paper Table 1
// (NE, OS, SR, SPL, CR, OB, TTS per goal mode, mean ± std over seeds) in Markdown, CSV and JSON,
// with two columns beyond the paper that make goal-free flight measurable: DFC, metres flown before
// the first contact, and TTC, seconds to the first contact over the episodes that had one.
//
//   std::vector<eval::TableRow> rows = eval::aggregate(results);
//   std::string md = eval::format_markdown(rows);   // one row per agent, a column group per mode
//   std::string js = eval::format_episode_result(results[0]);
#pragma once

#include <span>
#include <string>
#include <vector>

#include "engine/eval/episode_runner.h"
#include "engine/eval/metrics.h"

namespace skytopia::eval {

struct TableRow {
  std::string agent;
  GoalMode mode = GoalMode::kPoint;
  SummaryStats stats;  ///< over the seeds found for this agent and mode
};

/// Groups by agent (in order of first appearance) and mode (point, image, free), summarises each
/// seed's episodes, then takes mean and std over seeds.
std::vector<TableRow> aggregate(std::span<const EpisodeResult> results);

/// Paper Table 1: a row per agent; for each mode present, NE OS SR SPL CR OB TTS as "mean ± std".
std::string format_markdown(std::span<const TableRow> rows);
/// Long form: agent, mode, seeds, episodes, then <metric>_mean, <metric>_std for each metric.
std::string format_csv(std::span<const TableRow> rows);
std::string format_table_json(std::span<const TableRow> rows);

/// One episode's result: ids, agent, mode, seed, termination, metric terms and trajectory.
std::string format_episode_result(const EpisodeResult& r);
/// Inverse of format_episode_result; `source` names the input in errors.
EpisodeResult parse_episode_result(const std::string& text, const std::string& source);

}  // namespace skytopia::eval
