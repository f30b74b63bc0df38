// Training examples from demonstrations: resizing, state masking, normalisation and the sampler.
#include "policy/dataset.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "engine/core/error.h"
#include "engine/eval/goal_follower.h"
#include "policy/reactive_labels.h"
#include "policy/subgoal_vectors.h"
#include "tests/policy/demo_fixture.h"

namespace skytopia::policy {
namespace {

std::string demo_dir(const std::string& name, int flights, int steps) {
  const std::string dir = ::testing::TempDir() + "/" + name;
  testing::write_demonstrations(dir, flights, steps);
  return dir;
}

TEST(ResizeToUnit, AveragesEachBlock) {
  render::Frame f = render::Frame::sized(4, 4, false, false);
  for (int i = 0; i < 16; ++i) f.rgb[i * 3] = f.rgb[i * 3 + 1] = f.rgb[i * 3 + 2] = i * 10;
  float out[12];
  resize_to_unit(f, 2, out);
  // Top-left block holds pixels 0, 1, 4, 5 → (0 + 10 + 40 + 50) / 4 = 25.
  EXPECT_NEAR(out[0], 25 / 255.f, 1e-6);
  EXPECT_NEAR(out[3], 125 / 255.f, 1e-6);  // bottom-right: 10, 11, 14, 15
  EXPECT_FLOAT_EQ(out[4], out[0]);         // green plane, same values
}

TEST(PolicyState, NormalisesAndMasksTheGoalVector) {
  Normalizer n;
  n.state_mean.fill(1.f);
  n.state_std.fill(2.f);
  std::array<float, 13> raw;
  raw.fill(5.f);
  const auto with = policy_state(n, raw, true);
  const auto without = policy_state(n, raw, false);
  EXPECT_FLOAT_EQ(with[0], 2.f);
  EXPECT_FLOAT_EQ(with[7], 2.f);
  for (int d : {6, 7, 8}) EXPECT_EQ(without[d], 0.f);
  EXPECT_FLOAT_EQ(without[9], 2.f);
}

TEST(PolicyState, WithoutProprioceptionKeepsOnlyTheGoalVector) {
  Normalizer n;
  n.proprioception = false;
  std::array<float, 13> raw;
  raw.fill(3.f);
  const auto point = policy_state(n, raw, true);
  const auto free = policy_state(n, raw, false);
  for (int d = 0; d < 13; ++d) {
    const bool goal = d >= 6 && d <= 8;
    EXPECT_EQ(point[d], goal ? 3.f : 0.f) << d;
    EXPECT_EQ(free[d], 0.f) << d;
  }
}

TEST(PolicyState, TheMotionStateShowsSpeedAndYawRateUnlessDropped) {
  Normalizer n;
  n.proprioception = false;
  n.motion_state = true;
  std::array<float, 13> raw;
  raw.fill(3.f);
  const auto shown = policy_state(n, raw, false);
  const auto dropped = policy_state(n, raw, false, /*drop_motion=*/true);
  for (int d = 0; d < 13; ++d) {
    const bool motion = d == 0 || d == 1 || d == 5;
    EXPECT_EQ(shown[d], motion ? 3.f : 0.f) << d;
    EXPECT_EQ(dropped[d], 0.f) << d;
  }
  EXPECT_TRUE(parse_normalizer(normalizer_json(n), "n").motion_state);
  nlohmann::json old = normalizer_json(n);
  old.erase("motion_state");
  EXPECT_FALSE(parse_normalizer(old, "n").motion_state);  // checkpoints from before the switch
}

TEST(Normalizer, RoundTripsActionsAndJson) {
  Normalizer n;
  n.action_min = {-2.5f, -1.f, -1.f};
  n.action_max = {2.5f, 1.f, 0.5f};
  n.state_mean[3] = 0.25f;
  EXPECT_FLOAT_EQ(n.action_to_unit(0, 2.5f), 1.f);
  EXPECT_FLOAT_EQ(n.action_to_unit(2, -1.f), -1.f);
  EXPECT_NEAR(n.action_from_unit(2, n.action_to_unit(2, 0.1f)), 0.1f, 1e-6);
  const Normalizer back = parse_normalizer(normalizer_json(n), "n");
  EXPECT_EQ(back.action_max, n.action_max);
  EXPECT_EQ(back.state_mean, n.state_mean);
  EXPECT_TRUE(back.proprioception);
  n.proprioception = false;
  EXPECT_FALSE(parse_normalizer(normalizer_json(n), "n").proprioception);
  nlohmann::json old = normalizer_json(n);  // written before the switch existed
  old.erase("proprioception");
  EXPECT_TRUE(parse_normalizer(old, "n").proprioception);
  old["proprioception"] = 1;
  EXPECT_THROW(parse_normalizer(old, "n"), core::InputError);
  nlohmann::json bad = normalizer_json(n);
  bad["action_max"][1] = -1;
  EXPECT_THROW(parse_normalizer(bad, "n"), core::InputError);
  bad.erase("state_std");
  EXPECT_THROW(parse_normalizer(bad, "n"), core::InputError);
}

TEST(DemoDataset, CutsExamplesWithAClipAndAChunkAhead) {
  const std::string dir = demo_dir("ds_cut", 3, 30);
  const DemoDataset data(eval::list_flights(dir), 16);
  EXPECT_EQ(data.flights(), 3);
  EXPECT_EQ(data.examples(), 3u * (30 - 8 + 1));  // flights that end in motion: a full clip ahead
  const Normalizer norm = data.fit_normalizer();
  EXPECT_LT(norm.action_min[0], norm.action_max[0]);

  TrainConfig t;
  core::Rng rng(3);
  const Batch b = data.sample(40, t, norm, &rng);
  EXPECT_EQ(b.size, 40);
  EXPECT_EQ(b.view.size(), 40u * 3 * 16 * 16);
  EXPECT_EQ(b.clip.size(), 40u * 8 * 3 * 16 * 16);
  EXPECT_EQ(b.state.size(), 40u * 13);
  EXPECT_EQ(b.actions.size(), 40u * 7 * 3);
  for (float a : b.actions) {
    EXPECT_GE(a, -1.f - 1e-5f);
    EXPECT_LE(a, 1.f + 1e-5f);
  }
  for (int i = 0; i < b.size; ++i) {
    const bool point = b.modes[2 * i] > 0.5f;
    if (!point) {
      EXPECT_EQ(b.state[i * 13 + 6], 0.f);
    }
    if (b.modes[2 * i + 1] < 0.5f) {
      EXPECT_EQ(b.goal_view[i * 768 + 100], 0.f);
    }
  }
}

TEST(DemoDataset, ResidualLabelsAreTheExpertsMinusTheGoalFollowersCommand) {
  const std::string dir = demo_dir("ds_residual", 2, 30);
  const DemoDataset data(eval::list_flights(dir), 16);
  const Normalizer plain = data.fit_normalizer(), residual = data.fit_normalizer(true);
  EXPECT_FALSE(plain.residual);
  ASSERT_TRUE(residual.residual);
  EXPECT_TRUE(parse_normalizer(normalizer_json(residual), "n").residual);
  for (size_t index : {size_t{0}, data.examples() / 2, data.examples() - 1}) {
    const auto [flight, step] = data.example_at(index);
    const eval::FlightSteps& steps = data.flight_steps(flight);
    for (bool point_goal : {true, false}) {
      Batch a, b;
      data.fill(index, point_goal, false, 0, plain, &a);
      data.fill(index, point_goal, false, 0, residual, &b);
      const physics::Command gf =
          eval::goal_follower_command(steps.at(step, eval::demo_column("gx")),
                                      steps.at(step, eval::demo_column("gy")), point_goal);
      const float base[3] = {gf.vx, gf.vy, gf.yaw_rate};
      for (int n = 0; n < 7; ++n)
        for (int d = 0; d < 3; ++d)
          EXPECT_NEAR(plain.action_from_unit(d, a.actions[n * 3 + d]),
                      residual.action_from_unit(d, b.actions[n * 3 + d]) + base[d], 1e-4f)
              << index << " " << point_goal << " " << n << " " << d;
      for (int d = 0; d < 3; ++d) {  // the first label of the chunk is within the fitted range
        EXPECT_GE(b.actions[d], -1.f - 1e-5f);
        EXPECT_LE(b.actions[d], 1.f + 1e-5f);
      }
    }
  }
}

TEST(ReactiveLabels, ReadTheStoredDecimetresAndTheSkyAsNothing) {
  eval::FlightSteps steps;
  steps.rows = 2;
  steps.values.assign(2 * eval::kDemoColumns, 0.f);
  for (int row = 0; row < 2; ++row) {
    steps.values[row * eval::kDemoColumns + eval::demo_column("qw")] = 1.f;  // level, yaw 0
    steps.values[row * eval::kDemoColumns + eval::demo_column("gx")] = 5.f;  // 5 m ahead
  }
  std::vector<uint8_t> depth(2 * 16 * 16, 255);                 // row 0: the sky
  std::fill(depth.begin() + 16 * 16, depth.end(), uint8_t{4});  // row 1: a wall 0.4 m ahead
  const std::vector<float> l = reactive_labels(depth.data(), 16, steps);
  ASSERT_EQ(l.size(), 2u * 2 * 3);
  EXPECT_FLOAT_EQ(l[0], 1.f);  // open: cruise at the goal, with it and without
  EXPECT_NEAR(l[2], 0.f, 1e-6f);
  EXPECT_FLOAT_EQ(l[3], 1.f);
  EXPECT_EQ(l[6], 0.f);  // walled in: it stops and turns to look for a way
  EXPECT_NE(l[8], 0.f);
}

TEST(DemoDataset, ReactiveLabelsFollowTheGoalUnlessTheExampleIsGoalFree) {
  const std::string dir = demo_dir("ds_reactive", 2, 30);
  const DemoDataset expert(eval::list_flights(dir), 32);
  const DemoDataset reactive(eval::list_flights(dir), 32, {}, {.reactive_labels = true});
  const Normalizer a = expert.fit_normalizer(), r = reactive.fit_normalizer();
  EXPECT_NE(a.action_max, r.action_max);
  int free_differs = 0;
  for (size_t index = 0; index < reactive.examples(); index += 5) {
    Batch point, image, free, recorded;
    reactive.fill(index, true, false, 0, r, &point);
    reactive.fill(index, false, true, 0, r, &image);
    reactive.fill(index, false, false, 0, r, &free);
    expert.fill(index, true, false, 0, a, &recorded);
    EXPECT_EQ(point.actions, image.actions) << index;  // both know where the goal is
    free_differs += point.actions != free.actions;
    for (float u : point.actions) {
      EXPECT_GE(u, -1.f - 1e-5f);
      EXPECT_LE(u, 1.f + 1e-5f);
    }
    EXPECT_NE(recorded.actions, point.actions) << index;
  }
  EXPECT_GT(free_differs, 0);
}

// An L-shaped flight: 0.1 m a row east along y = 0 to (2, 0), then north to (2, 2), facing north
// (yaw π/2) throughout, with its goal at (2, 3).
eval::FlightSteps l_shaped_flight() {
  eval::FlightSteps s;
  const float c = std::cos(std::numbers::pi_v<float> / 4),
              sn = std::sin(std::numbers::pi_v<float> / 4);
  for (int t = 0; t <= 40; ++t) {
    std::array<float, eval::kDemoColumns> row{};
    const float x = t <= 20 ? 0.1f * t : 2.f, y = t <= 20 ? 0.f : 0.1f * (t - 20);
    row[eval::demo_column("x")] = x;
    row[eval::demo_column("y")] = y;
    row[eval::demo_column("goal_x")] = 2.f;
    row[eval::demo_column("goal_y")] = 3.f;
    row[eval::demo_column("qw")] = c;  // yaw π/2 about z
    row[eval::demo_column("qz")] = sn;
    row[eval::demo_column("gx")] = 3.f - y;  // the goal seen facing north: x north, y west
    row[eval::demo_column("gy")] = -(2.f - x);
    row[eval::demo_column("gz")] = 0.5f;
    s.values.insert(s.values.end(), row.begin(), row.end());
    ++s.rows;
  }
  return s;
}

TEST(SubgoalVectors, PointAlongThePathAtTheLengthStillToFly) {
  const eval::FlightSteps steps = l_shaped_flight();
  const std::vector<float> g =
      subgoal_vectors(steps, 0.95f);  // rows lie 0.1 m apart: a little under 1 m
  ASSERT_EQ(g.size(), 41u * 3);
  // Row 0 at (0, 0): 1 m along the path is (1, 0), east, which facing north is to the right; the
  // path still to fly is 2 + 2 + 1 m.
  EXPECT_NEAR(g[0], 0.f, 1e-4f);
  EXPECT_NEAR(g[1], -5.f, 1e-4f);
  EXPECT_NEAR(g[2], 0.5f, 1e-5f);  // the goal's height stays
  // Row 15 at (1.5, 0): the point is round the corner at (2, 0.5).
  EXPECT_NEAR(std::atan2(g[15 * 3], -g[15 * 3 + 1]), std::numbers::pi_v<float> / 4, 1e-3f);
  EXPECT_NEAR(std::hypot(g[15 * 3], g[15 * 3 + 1]), 3.5f, 1e-4f);
  // Row 35 at (2, 1.5): less than 1 m of the flight is left, so the goal itself, straight ahead.
  EXPECT_NEAR(g[35 * 3], 1.5f, 1e-4f);
  EXPECT_NEAR(g[35 * 3 + 1], 0.f, 1e-4f);
}

TEST(DemoDataset, SubgoalGoalVectorsReplaceTheStatesAndKeepTheLabels) {
  const std::string dir = demo_dir("ds_subgoal", 2, 30);
  const DemoDataset goal(eval::list_flights(dir), 16);
  const DemoDataset ahead(eval::list_flights(dir), 16, {}, {.subgoal_distance = 0.5f});
  const Normalizer n = goal.fit_normalizer();
  for (size_t index : {size_t{0}, goal.examples() / 2}) {
    Batch a, b;
    goal.fill(index, true, false, 0, n, &a);
    ahead.fill(index, true, false, 0, n, &b);
    EXPECT_EQ(a.actions, b.actions);
    const auto [flight, step] = goal.example_at(index);
    const std::vector<float> g = subgoal_vectors(goal.flight_steps(flight), 0.5f);
    for (int i = 0; i < 2; ++i) EXPECT_NE(a.state[6 + i], b.state[6 + i]) << index << " " << i;
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(b.state[6 + i], n.state_to_unit(6 + i, g[static_cast<size_t>(step) * 3 + i]),
                  1e-4f);
  }
}

TEST(DemoDataset, ReactiveLabelsSteerTowardTheSubgoalVectorWhenTheStateHoldsIt) {
  const std::string dir = demo_dir("ds_reactive_subgoal", 2, 30);
  const DemoDataset goal(eval::list_flights(dir), 16, {}, {.reactive_labels = true});
  const DemoDataset ahead(eval::list_flights(dir), 16, {},
                          {.reactive_labels = true, .subgoal_distance = 0.5f});
  const Normalizer n = goal.fit_normalizer();
  int point_differs = 0;
  for (size_t index = 0; index < goal.examples(); index += 3) {
    Batch a, b, a_free, b_free;
    goal.fill(index, true, false, 0, n, &a);
    ahead.fill(index, true, false, 0, n, &b);
    point_differs += a.actions != b.actions;
    goal.fill(index, false, false, 0, n, &a_free);
    ahead.fill(index, false, false, 0, n, &b_free);
    EXPECT_EQ(a_free.actions, b_free.actions) << index;  // goal-free labels read no goal vector
  }
  EXPECT_GT(point_differs, 0);
}

TEST(SubgoalVectors, WithGoalVectorsReplacesOnlyTheGoalColumns) {
  const eval::FlightSteps steps = l_shaped_flight();
  const std::vector<float> g = subgoal_vectors(steps, 0.95f);
  const eval::FlightSteps s = with_goal_vectors(steps, g);
  for (int t = 0; t < steps.rows; ++t)
    for (int c = 0; c < eval::kDemoColumns; ++c) {
      const int i = c - eval::demo_column("gx");
      EXPECT_FLOAT_EQ(s.at(t, c), i >= 0 && i < 3 ? g[t * 3 + i] : steps.at(t, c)) << t << " " << c;
    }
}

TEST(DemoDataset, FlightsThatArrivedGiveStopExamplesToTheirLastStep) {
  const std::string dir = ::testing::TempDir() + "/ds_hold";
  testing::write_demonstrations(dir, 2, 30, /*hold_steps=*/10);
  const DemoDataset data(eval::list_flights(dir), 16);
  EXPECT_EQ(data.examples(), 2u * 30);
  const Normalizer norm = data.fit_normalizer();
  Batch last, still;
  data.fill(data.examples() - 1, true, false, 0, norm, &last);  // step 29: the clip repeats it
  data.fill(data.examples() - 1, false, false, 0, norm, &still);
  const size_t image = 3 * 16 * 16;
  for (int k = 1; k < 8; ++k)
    EXPECT_TRUE(
        std::equal(last.clip.begin(), last.clip.begin() + image, last.clip.begin() + k * image));
  const float zero_vx = norm.action_to_unit(0, 0.f);
  for (int n = 0; n < 7; ++n) EXPECT_FLOAT_EQ(last.actions[n * 3], zero_vx);  // hold: stop
}

TEST(DemoDataset, NoiseAndBlurPerturbTheViewsButNeverTheEncodersClip) {
  const std::string dir = demo_dir("ds_augment", 2, 30);
  const DemoDataset data(eval::list_flights(dir), 16);
  const Normalizer norm = data.fit_normalizer();
  const size_t image = 3 * 16 * 16;
  const auto mean_change = [&](const TrainConfig& t) {
    core::Rng rng(4);
    const Batch b = data.sample(8, t, norm, &rng);
    double change = 0;
    for (int i = 0; i < b.size; ++i)
      for (size_t p = 0; p < image; ++p)
        change += std::abs(b.view[i * image + p] - b.clip[i * 8 * image + p]);  // o_t in the clip
    return change / (b.size * image);
  };
  TrainConfig plain;
  plain.jitter = 0;
  EXPECT_EQ(mean_change(plain), 0.0);
  TrainConfig noise = plain, blur = plain;
  noise.augment_noise = 1;
  blur.augment_blur = 1;
  for (const TrainConfig& t : {noise, blur}) {
    const double change = mean_change(t);
    EXPECT_GT(change, 0.005);
    EXPECT_LT(change, 0.15);  // the scene is still there
  }
}

TEST(DemoDataset, GoalModesFollowTheConfiguredCategorical) {
  const std::string dir = demo_dir("ds_modes", 2, 20);
  const DemoDataset data(eval::list_flights(dir), 16);
  TrainConfig t;
  t.goal_modes = {0, 0, 0, 1};  // always both goals
  core::Rng rng(1);
  const Batch b = data.sample(16, t, data.fit_normalizer(), &rng);
  for (int i = 0; i < 16; ++i) {
    EXPECT_EQ(b.modes[2 * i], 1.f);
    EXPECT_EQ(b.modes[2 * i + 1], 1.f);
  }
}

TEST(DemoDataset, TheGoalViewIsTheSubgoalViewEvaluationShowsAtTheStep) {
  // Subgoal g is shown up to row 10g + 9; the flight holds on its last row, so every row is an
  // example.
  const std::string dir = ::testing::TempDir() + "/ds_goal";
  testing::write_demonstrations(dir, 1, 30, /*hold_steps=*/1);
  const DemoDataset data(eval::list_flights(dir), 16);
  const Normalizer norm = data.fit_normalizer();
  Batch at0, at25, frame9, frame29;
  data.fill(0, false, true, 5, norm, &at0);  // Δ plays no part
  data.fill(25, false, true, 5, norm, &at25);
  data.fill(9, false, false, 0, norm, &frame9);
  data.fill(29, false, false, 0, norm, &frame29);
  EXPECT_EQ(at0.goal_view, frame9.view);  // no jitter in fill
  EXPECT_EQ(at25.goal_view, frame29.view);
  EXPECT_FLOAT_EQ(at0.goal_time[0], 10.f / eval::kDemoRateHz);  // the row where it advances
}

TEST(DemoDataset, AheadGoalViewsAreTheFrameAheadOrTheFlightsGoal) {
  const std::string dir = ::testing::TempDir() + "/ds_goal_ahead";
  testing::write_demonstrations(dir, 1, 20, /*hold_steps=*/1);
  const DemoDataset data(eval::list_flights(dir), 16, {}, {.goal_views_ahead = true});
  const Normalizer norm = data.fit_normalizer();
  Batch ahead, past_end, frame5, frame19;
  data.fill(0, false, true, 5, norm, &ahead);
  data.fill(5, false, false, 0, norm, &frame5);
  data.fill(0, false, true, 500, norm, &past_end);
  data.fill(19, false, false, 0, norm, &frame19);
  EXPECT_EQ(ahead.goal_view, frame5.view);
  EXPECT_EQ(past_end.goal_view, frame19.view);  // the last subgoal's view: the goal's
}

TEST(DemoDataset, TheGoalPoseIsWhereTheGoalViewWasTakenInTheHeadingFrame) {
  const std::string dir = demo_dir("ds_goal_pose", 1, 30);
  const std::vector<eval::FlightInfo> flights = eval::list_flights(dir);
  const DemoDataset subgoals(flights, 16);
  const DemoDataset ahead(flights, 16, {}, {.goal_views_ahead = true});
  const Normalizer norm = ahead.fit_normalizer();
  const eval::FlightSteps& s = ahead.flight_steps(0);
  const int x = eval::demo_column("x"), y = eval::demo_column("y"), yaw = eval::demo_column("yaw");
  Batch b;
  ahead.fill(4, false, true, 9, norm, &b);     // step 4, goal view at step 13
  ahead.fill(4, true, false, 9, norm, &b);     // no goal view: zeros
  ahead.fill(4, false, true, 500, norm, &b);   // past the end: the last row
  subgoals.fill(4, false, true, 0, norm, &b);  // subgoal 0, taken at row 9
  ASSERT_EQ(b.goal_pose.size(), 4u * 3);
  auto expect_pose = [&](const float* pose, int to) {
    const float h = s.at(4, yaw), dx = s.at(to, x) - s.at(4, x), dy = s.at(to, y) - s.at(4, y);
    EXPECT_NEAR(pose[0], std::cos(h) * dx + std::sin(h) * dy, 1e-5f);
    EXPECT_NEAR(pose[1], -std::sin(h) * dx + std::cos(h) * dy, 1e-5f);
    EXPECT_NEAR(pose[2], std::remainder(s.at(to, yaw) - h, 2 * std::numbers::pi_v<float>), 1e-5f);
    EXPECT_LE(std::abs(pose[2]), std::numbers::pi_v<float>);
    EXPECT_NE(pose[2], 0.f);
  };
  expect_pose(&b.goal_pose[0], 13);
  EXPECT_EQ(std::vector<float>(b.goal_pose.begin() + 3, b.goal_pose.begin() + 6),
            std::vector<float>(3, 0.f));
  expect_pose(&b.goal_pose[6], s.rows - 1);
  expect_pose(&b.goal_pose[9], 9);
}

TEST(DemoDataset, ExtrasCarryContextViewsAGoalTimeAndHeadingFrameWaypoints) {
  const std::string dir = demo_dir("ds_extras", 1, 30);
  const std::vector<eval::FlightInfo> flights = eval::list_flights(dir);
  const DemoDataset data(
      flights, 16, {},
      {.context_frames = 2, .waypoints = 3, .waypoint_spacing = 4, .goal_views_ahead = true});
  const Normalizer norm = data.fit_normalizer();
  Batch b, frame0, frame3;
  data.fill(10, false, false, 5, norm, &b);  // example 10 is step 10 of the only flight
  data.fill(0, false, false, 0, norm, &frame0);
  data.fill(3, false, false, 0, norm, &frame3);
  const size_t image = 3 * 16 * 16;
  ASSERT_EQ(b.context.size(), 2 * image);
  // Oldest first, one query (7 steps) apart: step 10 − 14 is before the start, so frame 0.
  EXPECT_EQ(std::vector<float>(b.context.begin(), b.context.begin() + image), frame0.view);
  EXPECT_EQ(std::vector<float>(b.context.begin() + image, b.context.end()), frame3.view);
  ASSERT_EQ(b.goal_time.size(), 1u);
  EXPECT_FLOAT_EQ(b.goal_time[0], 5.f / eval::kDemoRateHz);

  const eval::FlightSteps& s = data.flight_steps(0);
  const int x = eval::demo_column("x"), y = eval::demo_column("y");
  const float yaw = s.at(10, eval::demo_column("yaw"));
  ASSERT_EQ(b.waypoints.size(), 3u * 2);
  for (int k = 1; k <= 3; ++k) {
    const float dx = s.at(10 + 4 * k, x) - s.at(10, x), dy = s.at(10 + 4 * k, y) - s.at(10, y);
    EXPECT_NEAR(b.waypoints[2 * (k - 1)], std::cos(yaw) * dx + std::sin(yaw) * dy, 1e-5f);
    EXPECT_NEAR(b.waypoints[2 * (k - 1) + 1], -std::sin(yaw) * dx + std::cos(yaw) * dy, 1e-5f);
  }
  // Near the end, waypoints and the goal stay at the last row.
  Batch last;
  data.fill(data.examples() - 1, false, false, 100, norm, &last);  // step 22
  EXPECT_FLOAT_EQ(last.goal_time[0], 7.f / eval::kDemoRateHz);
  EXPECT_FLOAT_EQ(last.waypoints[4], last.waypoints[2]);
  EXPECT_FLOAT_EQ(last.waypoints[5], last.waypoints[3]);

  // A recurrent model's context also carries the chunks flown between the views.
  const DemoDataset recurrent(flights, 16, {}, {.context_frames = 2, .context_actions = true});
  Batch r;
  recurrent.fill(10, false, false, 0, norm, &r);
  ASSERT_EQ(r.context_actions.size(), 2u * 7 * 3);
  for (int i = 0; i < 7; ++i)
    for (int d = 0; d < 3; ++d) {
      const int from_oldest = 10 - 14 + i, into_now = 10 - 7 + i;
      EXPECT_FLOAT_EQ(r.context_actions[i * 3 + d],
                      from_oldest < 0 ? 0.f : norm.action_to_unit(d, s.at(from_oldest, 14 + d)));
      EXPECT_FLOAT_EQ(r.context_actions[(7 + i) * 3 + d],
                      norm.action_to_unit(d, s.at(into_now, 14 + d)));
    }

  Config vint;
  vint.method = "vint";
  vint.baseline.context = 3;
  EXPECT_EQ(example_extras(vint).waypoints, 5);
  EXPECT_EQ(example_extras(vint).waypoint_spacing, 10);
  vint.method = "nomad";
  EXPECT_EQ(example_extras(vint).context_frames, 3);
  EXPECT_EQ(example_extras(vint).waypoints, 0);
  EXPECT_FALSE(example_extras(vint).context_actions);
  vint.method = "navmorph";
  EXPECT_TRUE(example_extras(vint).context_actions);
  EXPECT_EQ(example_extras(vint).waypoints, 5);
}

TEST(DemoDataset, NamesABrokenShard) {
  const std::string dir = demo_dir("ds_broken", 1, 12);
  const std::vector<eval::FlightInfo> flights = eval::list_flights(dir);
  std::filesystem::resize_file(flights[0].shard, 4096);
  try {
    DemoDataset data(eval::list_flights(dir), 16);
    FAIL() << "a truncated shard was accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("000000.tar"), std::string::npos) << e.what();
  }
}

TEST(JitterColors, StaysInRangeAndChangesTheImage) {
  std::vector<float> image(3 * 8 * 8);
  for (size_t i = 0; i < image.size(); ++i) image[i] = (i % 17) / 16.f;
  std::vector<float> jittered = image;
  core::Rng rng(9);
  jitter_colors(jittered.data(), 8, 0.3f, &rng);
  EXPECT_NE(jittered, image);
  for (float v : jittered) {
    EXPECT_GE(v, 0.f);
    EXPECT_LE(v, 1.f);
  }
  std::vector<float> untouched = image;
  jitter_colors(untouched.data(), 8, 0.f, &rng);
  EXPECT_EQ(untouched, image);
}

}  // namespace
}  // namespace skytopia::policy
