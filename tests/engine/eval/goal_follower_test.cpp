// The goal follower turns to the goal and flies straight at it: it reaches a goal in the open
// and hits a wall that stands in the way.
#include "engine/eval/goal_follower.h"

#include <gtest/gtest.h>

#include "engine/eval/episode_runner.h"
#include "tests/engine/eval/eval_test_util.h"

namespace skytopia::eval {
namespace {

using testing::room_episode;
using testing::walled_room;

Observation seeing_goal(float gx, float gy) {
  Observation o;
  o.point_goal = true;
  o.state[6] = gx, o.state[7] = gy;
  return o;
}

TEST(GoalFollower, TurnsTowardTheGoalAndFliesAtIt) {
  GoalFollowerAgent agent;
  const physics::Command ahead = agent.act(seeing_goal(5.f, 0.f)).at(0);
  EXPECT_FLOAT_EQ(ahead.vx, 1.0f);
  EXPECT_FLOAT_EQ(ahead.yaw_rate, 0.f);
  const physics::Command left = agent.act(seeing_goal(0.f, 5.f)).at(0);
  EXPECT_FLOAT_EQ(left.vx, 0.f);  // too far off to advance: it turns in place first
  EXPECT_FLOAT_EQ(left.yaw_rate, 1.0f);
  const physics::Command right = agent.act(seeing_goal(5.f, -1.f)).at(0);
  EXPECT_LT(right.yaw_rate, 0.f);
  EXPECT_GT(right.vx, 0.f);
  const physics::Command near = agent.act(seeing_goal(0.1f, 0.f)).at(0);
  EXPECT_NEAR(near.vx, 0.08f, 1e-6f);  // slows to stop at the goal
}

TEST(GoalFollower, FliesStraightAheadWithoutAGoal) {
  GoalFollowerAgent agent;
  Observation o = seeing_goal(0.f, 5.f);
  o.point_goal = false;
  const physics::Command c = agent.act(o).at(0);
  EXPECT_FLOAT_EQ(c.vx, 1.0f);
  EXPECT_FLOAT_EQ(c.yaw_rate, 0.f);
}

TEST(GoalFollower, ReachesAGoalInTheOpenAndHitsAWallInTheWay) {
  const scene::Scene s = walled_room();
  EpisodeRunner runner(s, nullptr, {});
  GoalFollowerAgent agent;
  // Start facing +x; the goal is behind the start's left shoulder, in the open.
  const EpisodeResult open =
      runner.run(room_episode({3, 3, 1.4f}, {2, 7, 1.4f}), agent, GoalMode::kPoint, 0);
  EXPECT_EQ(open.outcome.termination, Termination::kSuccess);
  // The wall fills x in [6, 6.5]: a straight line to x = 8 meets it.
  const EpisodeResult blocked =
      runner.run(room_episode({3, 5, 1.4f}, {8, 5, 1.4f}), agent, GoalMode::kPoint, 0);
  EXPECT_EQ(blocked.outcome.termination, Termination::kCollision);
}

}  // namespace
}  // namespace skytopia::eval
