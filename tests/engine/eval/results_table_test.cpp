// Result tables: grouping by agent, mode and seed, the three formats, and per-episode JSON.
#include "engine/eval/results_table.h"

#include <gtest/gtest.h>

#include "engine/core/error.h"

namespace skytopia::eval {
namespace {

EpisodeResult result(const std::string& agent, GoalMode mode, uint64_t seed, bool success) {
  EpisodeResult r;
  r.episode_id = "indoor-07/0001";
  r.scene_id = "indoor-07";
  r.agent = agent;
  r.mode = mode;
  r.seed = seed;
  r.outcome = {success ? Termination::kSuccess : Termination::kCollision,
               300,
               success ? 0.2f : 3.f,
               success ? 0.2f : 2.f,
               12.f,
               10.f};
  r.trajectory = {{0, 0, 1.4f}, {1, 0, 1.4f}};
  r.queries = 43;
  return r;
}

TEST(ResultsTable, AggregatesPerAgentModeAndSeed) {
  // Seed 0: 2 of 2 succeed; seed 1: 1 of 2. SR per seed 100 and 50: mean 75, std 25.
  const std::vector<EpisodeResult> rs = {
      result("expert", GoalMode::kPoint, 0, true), result("expert", GoalMode::kPoint, 0, true),
      result("expert", GoalMode::kPoint, 1, true), result("expert", GoalMode::kPoint, 1, false),
      result("expert", GoalMode::kFree, 0, false), result("bc", GoalMode::kPoint, 0, false)};
  const std::vector<TableRow> rows = aggregate(rs);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].agent, "expert");
  EXPECT_EQ(rows[0].mode, GoalMode::kPoint);
  EXPECT_EQ(rows[0].stats.seeds, 2);
  EXPECT_EQ(rows[0].stats.mean.episodes, 4);
  EXPECT_DOUBLE_EQ(rows[0].stats.mean.sr, 75.0);
  EXPECT_DOUBLE_EQ(rows[0].stats.std.sr, 25.0);
  EXPECT_EQ(rows[1].mode, GoalMode::kFree);
  EXPECT_EQ(rows[2].agent, "bc");

  const std::string md = format_markdown(rows);
  EXPECT_NE(md.find("| Agent | point NE↓ | point OS↑ | point SR↑ | point SPL↑"), std::string::npos)
      << md;
  EXPECT_NE(md.find("free TTS↓ | free DFC↑ | free TTC↑ |"), std::string::npos) << md;
  EXPECT_NE(md.find("75.0 ± 25.0"), std::string::npos) << md;
  EXPECT_EQ(std::count(md.begin(), md.end(), '\n'), 4);  // header, rule, two agents

  const std::string csv = format_csv(rows);
  EXPECT_EQ(csv.rfind("agent,mode,seeds,episodes,ne_mean,ne_std,", 0), 0u) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
  EXPECT_NE(format_table_json(rows).find("\"sr\": 75.0"), std::string::npos);
}

TEST(ResultsTable, EpisodeResultRoundTrip) {
  const EpisodeResult r = result("expert", GoalMode::kImage, 2, true);
  const EpisodeResult back = parse_episode_result(format_episode_result(r), "r.json");
  EXPECT_EQ(back.episode_id, r.episode_id);
  EXPECT_EQ(back.agent, r.agent);
  EXPECT_EQ(back.mode, GoalMode::kImage);
  EXPECT_EQ(back.seed, 2u);
  EXPECT_EQ(back.outcome.termination, Termination::kSuccess);
  EXPECT_EQ(back.outcome.steps, 300);
  EXPECT_EQ(back.outcome.path_length, 12.f);
  EXPECT_EQ(back.trajectory, r.trajectory);
  EXPECT_THROW(parse_episode_result("{\"episode_id\": 3}", "r.json"), core::InputError);
}

}  // namespace
}  // namespace skytopia::eval
