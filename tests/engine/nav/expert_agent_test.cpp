// The privileged expert end to end: sampled episodes on a generated scene, flown through the
// EpisodeRunner with the real quadrotor, must succeed efficiently and reproducibly.
#include "engine/nav/expert_agent.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>

#include "engine/eval/episode_runner.h"
#include "engine/nav/episode_sampler.h"
#include "engine/nav/occupancy_grid.h"
#include "engine/scene/scene_generator.h"

namespace skytopia::nav {
namespace {

class Expert : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = std::make_unique<scene::Scene>(scene::generate_scene(*scene::find_scene("indoor-01")));
    SamplerOptions o;
    o.count = 8;
    o.seed = 3;
    episodes_ = std::make_unique<eval::EpisodeSet>(sample_episodes(*scene_, o));
  }
  static void TearDownTestSuite() {
    scene_.reset();
    episodes_.reset();
  }
  static std::unique_ptr<scene::Scene> scene_;
  static std::unique_ptr<eval::EpisodeSet> episodes_;
};
std::unique_ptr<scene::Scene> Expert::scene_;
std::unique_ptr<eval::EpisodeSet> Expert::episodes_;

TEST_F(Expert, ReachesEveryGoalAndStopsThere) {
  eval::EpisodeRunner runner(*scene_, nullptr);
  ExpertAgent expert(&scene_->sdf);
  for (const eval::Episode& e : episodes_->episodes) {
    float max_yaw_rate = 0.f, min_clearance = 1e9f;
    const eval::EpisodeResult r =
        runner.run(e, expert, eval::GoalMode::kPoint, 0, [&](const eval::StepRecord& s) {
          max_yaw_rate = std::max(max_yaw_rate, std::abs(s.command.yaw_rate));
          min_clearance = std::min(min_clearance, s.clearance);
          return true;
        });
    EXPECT_EQ(r.outcome.termination, eval::Termination::kSuccess) << e.episode_id;
    EXPECT_LT(r.outcome.final_distance, eval::kSuccessDistance) << e.episode_id;
    EXPECT_GT(eval::spl_term(r.outcome), 0.9f) << e.episode_id;
    EXPECT_LE(max_yaw_rate, 1.0f + 1e-6f) << e.episode_id;
    EXPECT_GT(min_clearance, 0.15f) << e.episode_id;  // well clear of the body radius
    EXPECT_EQ(r.queries, r.outcome.steps);            // a chunk of one: queried every control step
  }
}

TEST_F(Expert, NeverExceedsTheCruiseSpeedAndSlowsForTheGoal) {
  eval::EpisodeRunner runner(*scene_, nullptr);
  ExpertAgent expert(&scene_->sdf);
  const eval::Episode& e = episodes_->episodes[0];
  float max_speed = 0.f, last_speed = 0.f;
  runner.run(e, expert, eval::GoalMode::kPoint, 0, [&](const eval::StepRecord& s) {
    const float cmd = std::hypot(s.command.vx, s.command.vy);
    max_speed = std::max(max_speed, cmd);
    last_speed = s.state.velocity.norm();
    return true;
  });
  EXPECT_LE(max_speed, ExpertOptions{}.cruise_speed + 1e-5f);
  EXPECT_LT(last_speed, eval::kSuccessSpeed);
}

TEST_F(Expert, TheSameEpisodeGivesTheSameTrajectoryBitForBit) {
  eval::EpisodeRunner runner(*scene_, nullptr);
  ExpertAgent a(&scene_->sdf), b(&scene_->sdf);
  const eval::Episode& e = episodes_->episodes[1];
  const eval::EpisodeResult ra = runner.run(e, a, eval::GoalMode::kPoint, 7);
  const eval::EpisodeResult rb = runner.run(e, b, eval::GoalMode::kPoint, 7);
  ASSERT_EQ(ra.trajectory.size(), rb.trajectory.size());
  EXPECT_EQ(0, std::memcmp(ra.trajectory.data(), rb.trajectory.data(),
                           ra.trajectory.size() * sizeof(Eigen::Vector3f)));
}

TEST_F(Expert, WithTheGridItReplansFromStatesOffItsPath) {
  // Handed a straight path through the obstacles instead of the planned one, and started off it,
  // the expert with the grid replans and still arrives: what labelling DART and DAgger states
  // needs.
  const OccupancyGrid grid =
      OccupancyGrid::from_sdf(scene_->sdf, scene_->spec.bounds, scene_->spec.flight_z_min,
                              scene_->spec.flight_z_max, kDefaultInflation);
  SamplerOptions o;
  o.count = 3;
  o.seed = 11;
  o.difficulty = DifficultyLevel::kHard;  // the straight line is blocked
  const eval::EpisodeSet hard = sample_episodes(*scene_, grid, o);
  eval::EpisodeRunner runner(*scene_, nullptr);
  for (eval::Episode e : hard.episodes) {
    e.reference_path = {e.start_position, e.goal_position};
    ExpertAgent expert(&scene_->sdf, {}, &grid);
    const eval::EpisodeResult r = runner.run(e, expert, eval::GoalMode::kPoint, 0);
    EXPECT_EQ(r.outcome.termination, eval::Termination::kSuccess) << e.episode_id;
    EXPECT_GE(expert.replans(), 1) << e.episode_id;
  }
}

TEST_F(Expert, CornerSpeedFallsWithTheTurn) {
  // An L-shaped path: the planned speed drops towards the corner and to zero at the goal.
  eval::Episode e;
  e.start_position = {0, 0, 1.4f};
  e.goal_position = {10, 10, 1.4f};
  e.reference_path = {e.start_position, {10, 0, 1.4f}, e.goal_position};
  ExpertAgent expert(&scene_->sdf);
  expert.reset(e, eval::GoalMode::kPoint, 0);
  EXPECT_FLOAT_EQ(expert.profile_speed(0.f), ExpertOptions{}.cruise_speed);
  EXPECT_LT(expert.profile_speed(9.5f), expert.profile_speed(7.f));
  EXPECT_NEAR(expert.profile_speed(10.f), ExpertOptions{}.min_corner_speed, 1e-5f);
  EXPECT_NEAR(expert.profile_speed(20.f), 0.f, 1e-5f);
}

}  // namespace
}  // namespace skytopia::nav
