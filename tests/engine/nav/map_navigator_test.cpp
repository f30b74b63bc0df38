// The map navigator: a point along a plan, the map anchored at the goal from the goal vector
// alone, and in closed loop a U-shaped wall whose open side faces the start, which the memoryless
// reactive rule stays caught in and the navigator finds its way around.
#include "engine/nav/map_navigator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/eval/episode_runner.h"
#include "tests/engine/eval/eval_test_util.h"
#include "tests/engine/nav/depth_testing.h"

namespace skytopia::nav {
namespace {

TEST(PointAlong, WalksThePolylineAndStopsAtItsEnd) {
  const Path path{{{0, 0}, {1, 0}, {1, 2}}, 3.f};
  EXPECT_TRUE(point_along(path, 0.f).isApprox(Eigen::Vector2f(0, 0)));
  EXPECT_TRUE(point_along(path, 0.5f).isApprox(Eigen::Vector2f(0.5f, 0)));
  EXPECT_TRUE(point_along(path, 1.5f).isApprox(Eigen::Vector2f(1, 0.5f)));
  EXPECT_TRUE(point_along(path, 9.f).isApprox(Eigen::Vector2f(1, 2)));
}

// The state of a drone at `position`, turned by `yaw`, with the goal at `goal`.
eval::Observation observation_at(const Eigen::Vector3f& position, float yaw,
                                 const Eigen::Vector3f& goal) {
  physics::State s;
  s.position = position;
  s.orientation = Eigen::Quaternionf(Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()));
  eval::Observation obs;
  obs.state = eval::state_vector(s, &goal);
  obs.point_goal = true;
  return obs;
}

TEST(MapNavigator, AnchorsItsMapAtTheGoalFromTheGoalVector) {
  ReactiveOptions r;
  r.camera = render::Intrinsics::from_fov(render::kDefaultFovDeg, 64, 64);
  MapOptions o;
  o.reactive = r;
  MapNavigator navigator(o);
  EXPECT_EQ(navigator.map(), nullptr);
  // A wall 2 m ahead of a drone at (1, 5) facing +x, with the goal at (6, 5).
  render::Frame view = render::Frame::sized(64, 64, true, false);
  std::fill(view.depth.begin(), view.depth.end(), 2.f);
  const eval::Observation obs = observation_at({1, 5, 1.4f}, 0.f, {6, 5, 1.4f});
  const physics::Command c = navigator.command(view, obs);
  ASSERT_NE(navigator.map(), nullptr);
  const FlightMap& map = *navigator.map();
  // The drone is 5 m from the goal, which is the map's origin: the wall lies at x = -3.
  const Eigen::Vector2i wall = map.cell_of({-3.f, 0.f});
  EXPECT_TRUE(map.occupied(wall.x(), wall.y()));
  const Eigen::Vector2i before = map.cell_of({-4.f, 0.f});
  EXPECT_FALSE(map.occupied(before.x(), before.y()));
  // The plan goes round the seen wall, so the command turns away from the goal's straight line.
  ASSERT_TRUE(navigator.plan());
  EXPECT_GT(navigator.plan()->length, 5.f);
  EXPECT_NE(c.yaw_rate, 0.f);
  navigator.reset();
  EXPECT_EQ(navigator.map(), nullptr);
  // Without a point goal it has no position and keeps no map.
  eval::Observation free = obs;
  free.point_goal = false;
  navigator.command(view, free);
  EXPECT_EQ(navigator.map(), nullptr);
}

// A U of 0.5 m walls in the 10 m room, open toward -x: its back at x in [5.5, 6], y in [2.5, 7.5],
// its arms along y = 2.5-3 and 7-7.5 from x = 3.5.
float u_wall(float x, float y) {
  const auto box = [&](float x0, float x1, float y0, float y1) {
    const Eigen::Vector2f q(std::abs(x - (x0 + x1) / 2) - (x1 - x0) / 2,
                            std::abs(y - (y0 + y1) / 2) - (y1 - y0) / 2);
    return q.cwiseMax(0.f).norm() + std::min(q.maxCoeff(), 0.f);
  };
  return std::min(
      {box(5.5f, 6.f, 2.5f, 7.5f), box(3.5f, 6.f, 2.5f, 3.f), box(3.5f, 6.f, 7.f, 7.5f)});
}

TEST(MapAgent, FindsItsWayRoundAWallThatTheReactiveRuleStaysCaughtIn) {
  const scene::Scene s = eval::testing::room({{0.f, 0.f, 0.f}, {10.f, 10.f, 4.f}}, u_wall);
  testing::SdfDepthRenderer renderer(s);
  eval::RunnerOptions runner_options;
  runner_options.camera = render::Intrinsics::from_fov(render::kDefaultFovDeg, 48, 48);
  runner_options.max_steps = 2000;
  eval::EpisodeRunner runner(s, &renderer, runner_options);
  const eval::Episode e = eval::testing::room_episode({1.5f, 5.f, 1.4f}, {8.5f, 5.f, 1.4f});

  ReactiveOptions r;
  r.camera = runner_options.camera;
  ReactiveAgent memoryless(r);
  EXPECT_EQ(runner.run(e, memoryless, eval::GoalMode::kPoint, 0).outcome.termination,
            eval::Termination::kTimeout);
  MapOptions o;
  o.reactive = r;
  MapAgent mapping(o);
  EXPECT_TRUE(mapping.uses_depth());
  const eval::EpisodeResult result = runner.run(e, mapping, eval::GoalMode::kPoint, 0);
  EXPECT_EQ(result.outcome.termination, eval::Termination::kSuccess);
  // What it mapped includes the U's back wall, at its place relative to the goal.
  const FlightMap& map = *mapping.navigator().map();
  const Eigen::Vector2i back = map.cell_of(Eigen::Vector2f(5.6f, 5.f) - Eigen::Vector2f(8.5f, 5.f));
  EXPECT_TRUE(map.occupied(back.x(), back.y()));

  EXPECT_TRUE(testing::refuses_views_without_depth(mapping));
}

}  // namespace
}  // namespace skytopia::nav
