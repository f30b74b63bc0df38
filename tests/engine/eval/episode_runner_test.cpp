// EpisodeRunner's termination rules, observations and determinism, with scripted agents in an
// inline scene.
#include "engine/eval/episode_runner.h"

#include <gtest/gtest.h>

#include <cstring>

#include "engine/core/error.h"
#include "tests/engine/eval/eval_test_util.h"

namespace skytopia::eval {
namespace {

using testing::room_episode;
using testing::ScriptedAgent;
using testing::walled_room;

TEST(EpisodeRunner, FlyingIntoTheWallIsACollision) {
  const scene::Scene s = walled_room();
  EpisodeRunner runner(s, nullptr);
  ScriptedAgent agent({1.5f, 0.f, 0.f}, kChunkSize);
  const Episode e = room_episode({3, 5, 1.4f}, {8, 5, 1.4f});
  const EpisodeResult r = runner.run(e, agent, GoalMode::kPoint, 0);
  EXPECT_EQ(r.outcome.termination, Termination::kCollision);
  // It ends where the body first touches the wall: the centre within one radius of x = 6.
  EXPECT_GT(r.trajectory.back().x(), 6.f - 0.1f - 0.05f);
  EXPECT_LT(r.trajectory.back().x(), 6.f);
  EXPECT_EQ(r.trajectory.size(), static_cast<size_t>(r.outcome.steps) + 1);
}

TEST(EpisodeRunner, LeavingTheBoundsIsOutOfBounds) {
  const scene::Scene s = walled_room();
  EpisodeRunner runner(s, nullptr);
  ScriptedAgent agent({0.f, 1.5f, 0.f}, kChunkSize);  // body +y: world +y at yaw 0
  const EpisodeResult r =
      runner.run(room_episode({3, 8, 1.4f}, {3, 2, 1.4f}), agent, GoalMode::kPoint, 0);
  EXPECT_EQ(r.outcome.termination, Termination::kOutOfBounds);
  EXPECT_GT(r.trajectory.back().y(), 9.5f);
}

TEST(EpisodeRunner, HoveringAtTheGoalSucceedsAndElsewhereTimesOut) {
  const scene::Scene s = walled_room();
  RunnerOptions o;
  o.max_steps = 60;
  EpisodeRunner runner(s, nullptr, o);
  ScriptedAgent hover({0.f, 0.f, 0.f}, kChunkSize);
  const EpisodeResult near =
      runner.run(room_episode({3, 5, 1.4f}, {3.3f, 5, 1.4f}), hover, GoalMode::kPoint, 0);
  EXPECT_EQ(near.outcome.termination, Termination::kSuccess);
  EXPECT_EQ(near.outcome.steps, 1);
  const EpisodeResult far =
      runner.run(room_episode({3, 5, 1.4f}, {3.6f, 5, 1.4f}), hover, GoalMode::kPoint, 0);
  EXPECT_EQ(far.outcome.termination, Termination::kTimeout);
  EXPECT_EQ(far.outcome.steps, 60);
  EXPECT_NEAR(far.outcome.final_distance, 0.6f, 0.02f);
}

TEST(EpisodeRunner, PassingThroughTheGoalFastIsNotSuccess) {
  // Success needs a stop: at 1.5 m/s through the goal radius the episode goes on (to the wall).
  const scene::Scene s = walled_room();
  EpisodeRunner runner(s, nullptr);
  ScriptedAgent agent({1.5f, 0.f, 0.f}, kChunkSize);
  const EpisodeResult r =
      runner.run(room_episode({2, 5, 1.4f}, {4, 5, 1.4f}), agent, GoalMode::kPoint, 0);
  EXPECT_EQ(r.outcome.termination, Termination::kCollision);
  EXPECT_LT(r.outcome.min_distance, 0.1f);
  EXPECT_TRUE(oracle_success(r.outcome));
}

TEST(EpisodeRunner, ChunksRunWholeBeforeTheNextQuery) {
  const scene::Scene s = walled_room();
  RunnerOptions o;
  o.max_steps = 50;
  EpisodeRunner runner(s, nullptr, o);
  ScriptedAgent agent({0.3f, 0.f, 0.f}, kChunkSize);
  const EpisodeResult r =
      runner.run(room_episode({2, 5, 1.4f}, {5, 5, 1.4f}), agent, GoalMode::kPoint, 0);
  EXPECT_EQ(r.queries, (50 + kChunkSize - 1) / kChunkSize);
  ASSERT_GE(agent.seen.size(), 2u);
  EXPECT_EQ(agent.seen[0].step, 0);
  EXPECT_EQ(agent.seen[1].step, kChunkSize);
}

TEST(EpisodeRunner, TheGoalVectorIsMaskedOutsidePointMode) {
  const scene::Scene s = walled_room();
  RunnerOptions o;
  o.max_steps = 1;
  EpisodeRunner runner(s, nullptr, o);
  ScriptedAgent agent({0.f, 0.f, 0.f}, 1);
  const Episode e = room_episode({2, 5, 1.4f}, {5, 7, 1.4f});
  runner.run(e, agent, GoalMode::kPoint, 0);
  // Yaw 0: body axes are world axes, so the body goal vector is goal - start.
  EXPECT_NEAR(agent.seen[0].state[6], 3.f, 1e-5f);
  EXPECT_NEAR(agent.seen[0].state[7], 2.f, 1e-5f);
  EXPECT_NEAR(agent.seen[0].state[9], 1.f, 1e-6f);  // qw of a level, unrotated body
  EXPECT_TRUE(agent.seen[0].point_goal);
  for (GoalMode m : {GoalMode::kImage, GoalMode::kFree}) {
    runner.run(e, agent, m, 0);
    EXPECT_EQ(agent.seen[0].state[6], 0.f);
    EXPECT_EQ(agent.seen[0].state[7], 0.f);
    EXPECT_FALSE(agent.seen[0].point_goal);
  }
}

TEST(EpisodeRunner, BadEpisodesAreInputErrorsNamingThem) {
  const scene::Scene s = walled_room();
  EpisodeRunner runner(s, nullptr);
  ScriptedAgent agent({0.f, 0.f, 0.f}, 1);
  Episode inside = room_episode({6.2f, 5, 1.4f}, {3, 5, 1.4f});
  inside.episode_id = "room/0042";
  try {
    runner.run(inside, agent, GoalMode::kPoint, 0);
    FAIL() << "a start inside the wall must be refused";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("room/0042"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("inside an obstacle"), std::string::npos) << e.what();
  }
  Episode other = room_episode({3, 5, 1.4f}, {4, 5, 1.4f});
  other.scene_id = "urban-07";
  EXPECT_THROW(runner.run(other, agent, GoalMode::kPoint, 0), core::InputError);
  EXPECT_THROW(runner.run(room_episode({3, 9.8f, 1.4f}, {4, 5, 1.4f}), agent, GoalMode::kPoint, 0),
               core::InputError);
}

TEST(EpisodeRunner, TheCallbackCanStopAnEpisode) {
  const scene::Scene s = walled_room();
  EpisodeRunner runner(s, nullptr);
  ScriptedAgent agent({0.5f, 0.f, 0.f}, kChunkSize);
  int calls = 0;
  const EpisodeResult r = runner.run(room_episode({2, 5, 1.4f}, {5, 5, 1.4f}), agent,
                                     GoalMode::kPoint, 0, [&](const StepRecord& rec) {
                                       EXPECT_EQ(rec.step, ++calls);
                                       return rec.step < 10;
                                     });
  EXPECT_EQ(r.outcome.termination, Termination::kStopped);
  EXPECT_EQ(r.outcome.steps, 10);
}

TEST(EpisodeRunner, TheSameSeedGivesTheSameTrajectoryBitForBit) {
  const scene::Scene s = walled_room();
  EpisodeRunner runner(s, nullptr);
  ScriptedAgent a({1.f, 0.4f, 0.5f}, kChunkSize), b({1.f, 0.4f, 0.5f}, kChunkSize);
  const Episode e = room_episode({2, 3, 1.4f}, {5, 7, 1.4f});
  const EpisodeResult ra = runner.run(e, a, GoalMode::kPoint, 3);
  const EpisodeResult rb = runner.run(e, b, GoalMode::kPoint, 3);
  ASSERT_EQ(ra.trajectory.size(), rb.trajectory.size());
  EXPECT_EQ(0, std::memcmp(ra.trajectory.data(), rb.trajectory.data(),
                           ra.trajectory.size() * sizeof(Eigen::Vector3f)));
}

TEST(EpisodeRunner, ProgressAlongAPolyline) {
  const std::vector<Eigen::Vector3f> path = {{0, 0, 1}, {4, 0, 1}, {4, 3, 1}};
  EXPECT_NEAR(progress_along(path, {2, 0.5f, 1}), 2.f, 1e-6f);
  EXPECT_NEAR(progress_along(path, {4.5f, 1, 1}), 5.f, 1e-6f);
  EXPECT_NEAR(progress_along(path, {9, 9, 1}), 7.f, 1e-6f);
}

}  // namespace
}  // namespace skytopia::eval
