// The paper's metrics on hand-made outcomes and trajectories.
#include "engine/eval/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace skytopia::eval {
namespace {

EpisodeOutcome outcome(Termination t, float ne, float min_d, float d, float l, int steps) {
  return {t, steps, ne, min_d, d, l};
}

TEST(Metrics, PathLengthOfAnLShapedTrajectory) {
  const std::vector<Eigen::Vector3f> p = {{0, 0, 1}, {3, 0, 1}, {3, 4, 1}};
  EXPECT_FLOAT_EQ(path_length(p), 7.f);
  EXPECT_FLOAT_EQ(path_length(std::vector<Eigen::Vector3f>{}), 0.f);
  EXPECT_FLOAT_EQ(min_distance(p, {3, 2, 1}), 2.f);
}

TEST(Metrics, SplWithADetourIsGeodesicOverExecuted) {
  // ℓ = 10, d = 12.5: SPL term 0.8. A path shorter than ℓ (cut corner) counts as 1, not more.
  EXPECT_FLOAT_EQ(spl_term(outcome(Termination::kSuccess, 0.2f, 0.1f, 12.5f, 10.f, 300)), 0.8f);
  EXPECT_FLOAT_EQ(spl_term(outcome(Termination::kSuccess, 0.2f, 0.1f, 9.f, 10.f, 300)), 1.f);
  EXPECT_FLOAT_EQ(spl_term(outcome(Termination::kCollision, 0.2f, 0.1f, 10.f, 10.f, 300)), 0.f);
  EXPECT_FLOAT_EQ(spl_term(outcome(Termination::kTimeout, 0.3f, 0.1f, 10.f, 10.f, 3000)), 0.f);
}

TEST(Metrics, OracleSuccessWithoutSuccess) {
  // Passed within 0.8 m of the goal, then crashed: OS counts it, SR does not.
  const EpisodeOutcome o = outcome(Termination::kCollision, 2.5f, 0.8f, 14.f, 12.f, 500);
  EXPECT_TRUE(oracle_success(o));
  const Summary s = summarize(std::vector<EpisodeOutcome>{o});
  EXPECT_DOUBLE_EQ(s.os, 100.0);
  EXPECT_DOUBLE_EQ(s.sr, 0.0);
  EXPECT_DOUBLE_EQ(s.cr, 100.0);
  EXPECT_DOUBLE_EQ(s.spl, 0.0);
  EXPECT_FLOAT_EQ(s.ne, 2.5f);
  EXPECT_TRUE(std::isnan(s.tts));
  EXPECT_FALSE(oracle_success(outcome(Termination::kTimeout, 3.f, 1.01f, 5.f, 5.f, 3000)));
}

TEST(Metrics, SummaryOfFourEpisodes) {
  const std::vector<EpisodeOutcome> o = {
      outcome(Termination::kSuccess, 0.2f, 0.1f, 10.f, 10.f, 200),   // SPL 1
      outcome(Termination::kSuccess, 0.4f, 0.3f, 20.f, 10.f, 400),   // SPL 0.5
      outcome(Termination::kOutOfBounds, 6.f, 3.f, 8.f, 10.f, 150),  // OB
      outcome(Termination::kCollision, 1.4f, 0.9f, 9.f, 10.f, 100),  // CR, OS
  };
  const Summary s = summarize(o);
  EXPECT_EQ(s.episodes, 4);
  EXPECT_NEAR(s.ne, (0.2 + 0.4 + 6.0 + 1.4) / 4, 1e-6);
  EXPECT_DOUBLE_EQ(s.sr, 50.0);
  EXPECT_DOUBLE_EQ(s.os, 75.0);
  EXPECT_NEAR(s.spl, 1.5 / 4, 1e-6);
  EXPECT_DOUBLE_EQ(s.cr, 25.0);
  EXPECT_DOUBLE_EQ(s.ob, 25.0);
  EXPECT_DOUBLE_EQ(s.tts, 300.0);  // successes only
  // Goal-free measures: metres before the first contact over all four, seconds to it over the two
  // that had one (150 and 100 steps at 50 Hz).
  EXPECT_NEAR(s.dfc, (10 + 20 + 8 + 9) / 4.0, 1e-6);
  EXPECT_NEAR(s.ttc, (3.0 + 2.0) / 2, 1e-6);
  EXPECT_TRUE(std::isnan(time_to_contact(o[0])));
  EXPECT_TRUE(std::isnan(summarize(std::vector<EpisodeOutcome>{o[0]}).ttc));
}

TEST(Metrics, MeanAndStdOverSeedsSkipsMissingTts) {
  Summary a, b, c;
  a.sr = 40, b.sr = 60, c.sr = 50;
  a.tts = 100, b.tts = 200, c.tts = std::nan("");
  const SummaryStats st = mean_and_std(std::vector<Summary>{a, b, c});
  EXPECT_EQ(st.seeds, 3);
  EXPECT_DOUBLE_EQ(st.mean.sr, 50.0);
  EXPECT_NEAR(st.std.sr, std::sqrt(200.0 / 3.0), 1e-9);  // population std
  EXPECT_DOUBLE_EQ(st.mean.tts, 150.0);
  EXPECT_DOUBLE_EQ(st.std.tts, 50.0);
}

TEST(Metrics, EmptySetIsNaNNotZero) {
  const Summary s = summarize(std::vector<EpisodeOutcome>{});
  EXPECT_EQ(s.episodes, 0);
  EXPECT_TRUE(std::isnan(s.sr));
}

}  // namespace
}  // namespace skytopia::eval
