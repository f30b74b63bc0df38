// The reactive depth agent: its geometry (depth pixels to obstacle points, free corridors), its
// choice of bearing, and in closed loop a pillar that the goal follower flies into and it flies
// around, with depth from a renderer that sphere-traces the scene's SDF.
#include "engine/nav/reactive_agent.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/error.h"
#include "engine/eval/episode_runner.h"
#include "engine/eval/goal_follower.h"
#include "tests/engine/eval/eval_test_util.h"
#include "tests/engine/nav/depth_testing.h"

namespace skytopia::nav {
namespace {

// A view whose every pixel sees a fronto-parallel wall at z-depth `depth`.
render::Frame wall_view(const ReactiveOptions& o, float depth) {
  render::Frame f = render::Frame::sized(o.camera.width, o.camera.height, true, false);
  std::fill(f.depth.begin(), f.depth.end(), depth);
  return f;
}

TEST(ObstaclePoints, AWallAheadGivesPointsAtItsDistanceOnlyNearTheDronesHeight) {
  const ReactiveOptions o;
  const std::vector<Eigen::Vector2f> points =
      obstacle_points(wall_view(o, 2.f), Eigen::Quaternionf::Identity(), o);
  ASSERT_FALSE(points.empty());
  // The band keeps a strip of rows: 0.6 m of the wall's 2 · 2 · tan(vfov / 2) m.
  const size_t all = (o.camera.width / o.stride) * (o.camera.height / o.stride);
  const float share = 2 * o.band / (2 * 2.f * o.camera.tan_half_fov_y());
  EXPECT_NEAR(static_cast<float>(points.size()) / all, share, 0.02f);
  for (const Eigen::Vector2f& p : points) {
    EXPECT_NEAR(p.x(), 2.f, 1e-4f);
    EXPECT_LE(std::abs(p.y()), 2.f * o.camera.tan_half_fov_x() + 1e-3f);
  }
  // Turned in yaw, the level heading frame is the same: the wall is still 2 m ahead.
  const Eigen::Quaternionf turned(Eigen::AngleAxisf(1.f, Eigen::Vector3f::UnitZ()));
  EXPECT_NEAR(obstacle_points(wall_view(o, 2.f), turned, o).front().x(), 2.f, 1e-4f);
  // Open sky (no depth) and walls beyond the range give none.
  EXPECT_TRUE(obstacle_points(wall_view(o, 0.f), Eigen::Quaternionf::Identity(), o).empty());
  EXPECT_TRUE(obstacle_points(wall_view(o, 9.f), Eigen::Quaternionf::Identity(), o).empty());
}

TEST(FreeDistance, ACorridorIsBlockedOnlyByPointsWithinItsHalfWidth) {
  const std::vector<Eigen::Vector2f> points = {{2.f, 0.f}, {1.f, 1.f}};
  EXPECT_FLOAT_EQ(free_distance(points, 0.f, 0.3f, 4.f), 2.f);
  EXPECT_NEAR(free_distance(points, static_cast<float>(M_PI) / 4, 0.3f, 4.f), std::sqrt(2.f),
              1e-5f);
  EXPECT_FLOAT_EQ(free_distance(points, -0.5f, 0.3f, 4.f), 4.f);  // right of both
  EXPECT_FLOAT_EQ(free_distance({}, 0.f, 0.3f, 4.f), 4.f);
  EXPECT_FLOAT_EQ(free_distance({{-1.f, 0.f}}, 0.f, 0.3f, 4.f), 4.f);  // behind
}

TEST(ReactiveCommand, FliesAtAnOpenGoalAndAroundABlockedOne) {
  const ReactiveOptions o;
  const float half_fov = std::atan(o.camera.tan_half_fov_x());
  const physics::Command open = reactive_command({}, Eigen::Vector2f(5, 0), half_fov, o);
  EXPECT_FLOAT_EQ(open.vx, o.cruise_speed);
  EXPECT_NEAR(open.vy, 0.f, 1e-6f);
  EXPECT_NEAR(open.yaw_rate, 0.f, 1e-6f);
  // A wall 1.5 m ahead from the right to 0.2 m left of the axis: it steers left of it.
  std::vector<Eigen::Vector2f> wall;
  for (float y = -3.f; y <= 0.2f; y += 0.05f) wall.push_back({1.5f, y});
  const physics::Command around = reactive_command(wall, Eigen::Vector2f(5, 0), half_fov, o);
  EXPECT_GT(around.vy, 0.f);
  EXPECT_GT(around.yaw_rate, 0.f);
  // A goal behind is turned to on the spot; a near goal is approached slowly.
  const physics::Command behind = reactive_command({}, Eigen::Vector2f(-2, -1), half_fov, o);
  EXPECT_EQ(behind.vx, 0.f);
  EXPECT_LT(behind.yaw_rate, 0.f);
  EXPECT_NEAR(reactive_command({}, Eigen::Vector2f(0.2f, 0), half_fov, o).vx, 0.16f, 1e-5f);
  // Without a goal it flies straight ahead through open space.
  EXPECT_FLOAT_EQ(reactive_command({}, std::nullopt, half_fov, o).vx, o.cruise_speed);
}

// A 1 m square pillar at x, y ∈ [4.5, 5.5], the whole room high, in a 10 m room.
scene::Scene pillar_room() {
  return eval::testing::room({{0.f, 0.f, 0.f}, {10.f, 10.f, 4.f}}, [](float x, float y) {
    const Eigen::Vector2f q(std::abs(x - 5.f) - 0.5f, std::abs(y - 5.f) - 0.5f);
    return q.cwiseMax(0.f).norm() + std::min(q.maxCoeff(), 0.f);
  });
}

TEST(ReactiveAgent, FliesAroundAPillarThatTheGoalFollowerHits) {
  const scene::Scene s = pillar_room();
  testing::SdfDepthRenderer renderer(s);
  eval::RunnerOptions runner_options;
  runner_options.camera = render::Intrinsics::from_fov(render::kDefaultFovDeg, 48, 48);
  runner_options.max_steps = 1500;
  eval::EpisodeRunner runner(s, &renderer, runner_options);
  const eval::Episode e = eval::testing::room_episode({2, 5.05f, 1.4f}, {8, 5.05f, 1.4f});

  eval::GoalFollowerAgent blind;
  EXPECT_EQ(runner.run(e, blind, eval::GoalMode::kPoint, 0).outcome.termination,
            eval::Termination::kCollision);
  ReactiveOptions o;
  o.camera = runner_options.camera;
  ReactiveAgent seeing(o);
  EXPECT_TRUE(seeing.uses_depth());
  const eval::EpisodeResult r = runner.run(e, seeing, eval::GoalMode::kPoint, 0);
  EXPECT_EQ(r.outcome.termination, eval::Termination::kSuccess);
  // Without a goal it flies on, and stays clear of the pillar and the walls for a while.
  runner_options.max_steps = 300;
  eval::EpisodeRunner short_runner(s, &renderer, runner_options);
  const eval::EpisodeResult free = short_runner.run(e, seeing, eval::GoalMode::kFree, 0);
  EXPECT_EQ(free.outcome.termination, eval::Termination::kTimeout);

  // A remote vehicle's views carry no true depth: refused before the flight.
  struct Remote : eval::Vehicle {
    void reset(const eval::Episode&) override {}
    physics::State state() const override { return {}; }
    physics::Contact step(const physics::Command&) override { return physics::Contact::kNone; }
    physics::Command command() const override { return {}; }
    render::Frame view() override { return render::Frame::sized(8, 8, false, false); }
  } remote;
  EXPECT_THROW(runner.run(e, seeing, eval::GoalMode::kPoint, 0, {}, &remote), core::InputError);

  EXPECT_TRUE(testing::refuses_views_without_depth(seeing));
}

}  // namespace
}  // namespace skytopia::nav
