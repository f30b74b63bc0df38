#include "engine/eval/evaluation.h"

#include <gtest/gtest.h>

#include <set>
#include <tuple>

#include "engine/core/error.h"

namespace skytopia::eval {
namespace {

const std::vector<GoalMode> kModes = {GoalMode::kPoint, GoalMode::kImage, GoalMode::kFree};
const std::vector<uint64_t> kSeeds = {0, 1, 2};

TEST(PlanRuns, WholeEvaluationIsEpisodesTimesModesTimesSeedsInThatOrder) {
  const std::vector<PlannedRun> runs = plan_runs(2, kModes, kSeeds, {});
  ASSERT_EQ(runs.size(), 18u);
  EXPECT_EQ(runs[0].episode, 0u);
  EXPECT_EQ(runs[0].mode, GoalMode::kPoint);
  EXPECT_EQ(runs[0].seed, 0u);
  EXPECT_EQ(runs[1].seed, 1u);
  EXPECT_EQ(runs[3].mode, GoalMode::kImage);
  EXPECT_EQ(runs[9].episode, 1u);
  EXPECT_EQ(runs[17].mode, GoalMode::kFree);
  EXPECT_EQ(runs[17].seed, 2u);
}

TEST(PlanRuns, ShardsSplitTheRunsEvenlyAndFlyEachOnce) {
  const size_t all = plan_runs(7, kModes, kSeeds, {}).size();
  for (size_t n : {1u, 2u, 4u, 5u, 63u, 64u}) {
    std::set<std::tuple<size_t, GoalMode, uint64_t>> seen;
    size_t smallest = all, largest = 0;
    for (size_t i = 0; i < n; ++i) {
      const std::vector<PlannedRun> part = plan_runs(7, kModes, kSeeds, {i, n});
      smallest = std::min(smallest, part.size());
      largest = std::max(largest, part.size());
      for (const PlannedRun& r : part)
        EXPECT_TRUE(seen.insert({r.episode, r.mode, r.seed}).second) << "flown twice, n " << n;
    }
    EXPECT_EQ(seen.size(), all) << "n " << n;
    EXPECT_LE(largest - smallest, 1u) << "n " << n;
  }
}

TEST(ParseShard, ReadsIOverNAndRefusesTheRest) {
  EXPECT_EQ(parse_shard("", "--shard").count, 1u);
  const Shard s = parse_shard("3/8", "--shard");
  EXPECT_EQ(s.index, 3u);
  EXPECT_EQ(s.count, 8u);
  for (const char* bad : {"8/8", "1/0", "1", "a/b", "1/2/3", "-1/2", "1/200000", "1/2x"}) {
    try {
      parse_shard(bad, "--shard");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const core::InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--shard:", 0), 0u) << e.what();
    }
  }
}

TEST(MayCopySeeds, OnlyWhenNothingDrawsFromTheSeed) {
  EXPECT_TRUE(may_copy_seeds(false, false, false, false));
  EXPECT_FALSE(may_copy_seeds(true, false, false, false));
  EXPECT_FALSE(may_copy_seeds(false, true, false, false));
  EXPECT_FALSE(may_copy_seeds(false, false, true, false));
  EXPECT_FALSE(may_copy_seeds(false, false, false, true));
}

}  // namespace
}  // namespace skytopia::eval
