// Recording training flights: the expert's clean labels under DART noise, stop examples after
// arrival, DAgger chunks of a learner, and goal views equal to what evaluation shows.
#include "engine/eval/recorder.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/nav/episode_sampler.h"
#include "engine/nav/expert_agent.h"
#include "engine/render/tile_rasterizer.h"
#include "tests/engine/eval/eval_test_util.h"

namespace skytopia::eval {
namespace {

using testing::room_episode;
using testing::ScriptedAgent;
using testing::walled_room;

// walled_room with a coloured Gaussian every 0.25 m on its wall and floor, so views differ.
scene::Scene painted_room() {
  scene::Scene s = walled_room();
  for (float y = 0.5f; y <= 9.5f; y += 0.25f)
    for (float z = 0.f; z <= 4.f; z += 0.25f) {
      s.gaussians.positions.emplace_back(6.f, y, z);
      s.gaussians.sh.insert(s.gaussians.sh.end(), {std::sin(y) * 1.5f, std::cos(z) * 1.5f, 0.3f});
    }
  for (float x = 0.5f; x <= 6.f; x += 0.25f)
    for (float y = 0.5f; y <= 9.5f; y += 0.25f) {
      s.gaussians.positions.emplace_back(x, y, 0.f);
      s.gaussians.sh.insert(s.gaussians.sh.end(), {0.2f, std::sin(x + y) * 1.5f, std::cos(x)});
    }
  const size_t n = s.gaussians.positions.size();
  s.gaussians.scales.assign(n, Eigen::Vector3f::Constant(0.12f));
  s.gaussians.rotations.assign(n, Eigen::Vector4f(1, 0, 0, 0));
  s.gaussians.opacities.assign(n, 0.9f);
  return s;
}

Episode with_subgoals(Episode e) {
  e.subgoals = nav::subgoals_along(e.reference_path, 1.f);
  e.goal_yaw = e.subgoals.back().yaw;
  return e;
}

RecordOptions small_options() {
  RecordOptions o;
  o.runner.camera = render::Intrinsics::from_fov(render::kDefaultFovDeg, 64, 64);
  o.image_size = 16;
  return o;
}

float column(const Flight& f, int row, const char* name) {
  return f.steps[static_cast<size_t>(row)][static_cast<size_t>(demo_column(name))];
}

class Recorder : public ::testing::Test {
 protected:
  void SetUp() override { renderer_.set_cloud(scene_.gaussians); }
  scene::Scene scene_ = painted_room();
  render::TileRasterizer renderer_{1};
};

TEST_F(Recorder, LabelsAreTheExpertsCleanCommandsWhileDartNoiseFlies) {
  const Episode e = with_subgoals(room_episode({1.5f, 5, 1.4f}, {4.5f, 5, 1.4f}));
  nav::ExpertAgent expert(&scene_.sdf);
  RecordOptions o = small_options();
  const Flight clean = record_flight(scene_, renderer_, e, expert, nullptr, o);
  ASSERT_EQ(clean.outcome.termination, Termination::kSuccess);
  ASSERT_EQ(clean.steps.size(), static_cast<size_t>(clean.outcome.steps));
  EXPECT_EQ(clean.frames.size(), clean.steps.size() * 16 * 16 * 3);
  for (int t = 0; t < static_cast<int>(clean.steps.size()); ++t) {
    EXPECT_EQ(column(clean, t, "e_vx"), column(clean, t, "a_vx")) << t;
    EXPECT_EQ(column(clean, t, "expert_flying"), 1.f);
  }
  o.dart_sigma = 0.3f;
  o.seed = 5;
  const Flight noisy = record_flight(scene_, renderer_, e, expert, nullptr, o);
  double off = 0;
  for (int t = 0; t < static_cast<int>(noisy.steps.size()); ++t)
    off += std::abs(column(noisy, t, "e_vy") - column(noisy, t, "a_vy"));
  EXPECT_GT(off / noisy.steps.size(), 0.05);  // the executed command is not the label
  EXPECT_FLOAT_EQ(noisy.recording.dart_sigma, 0.3f);
}

TEST_F(Recorder, AfterArrivalTheExpertHoldsForTheHoldSteps) {
  const Episode e = with_subgoals(room_episode({2, 5, 1.4f}, {3.5f, 5, 1.4f}));
  nav::ExpertAgent expert(&scene_.sdf);
  RecordOptions o = small_options();
  o.hold_steps = 40;
  const Flight f = record_flight(scene_, renderer_, e, expert, nullptr, o);
  ASSERT_EQ(f.outcome.termination, Termination::kSuccess);
  ASSERT_GT(f.recording.arrival_step, 0);
  const int rows = static_cast<int>(f.steps.size());
  EXPECT_EQ(rows - f.recording.arrival_step, 40);
  for (int t = 0; t < rows; ++t)
    EXPECT_EQ(column(f, t, "holding"), t >= f.recording.arrival_step ? 1.f : 0.f) << t;
  for (int t = rows - 10; t < rows; ++t) EXPECT_LT(std::abs(column(f, t, "a_vx")), 0.05f) << t;
  EXPECT_LT(f.outcome.final_distance, kSuccessDistance);  // it stayed
}

// Replays a recorded flight's executed commands in image-goal mode and keeps the goal views the
// runner shows, shrunk as a policy shrinks them.
class Replay : public Agent {
 public:
  Replay(const Flight& f, int size) : flight_(f), size_(size) {}
  std::string name() const override { return "replay"; }
  bool uses_images() const override { return false; }
  void reset(const Episode&, GoalMode, uint64_t) override {}
  std::vector<physics::Command> act(const Observation& o) override {
    shown.push_back(render::resize_area(*o.goal_image, size_));
    const auto& row = flight_.steps[static_cast<size_t>(o.step)];
    return {{row[demo_column("e_vx")], row[demo_column("e_vy")], row[demo_column("e_yaw_rate")]}};
  }
  std::vector<std::vector<uint8_t>> shown;

 private:
  const Flight& flight_;
  int size_;
};

TEST_F(Recorder, GoalViewsEqualWhatEvaluationShowsAtTheSamePose) {
  const Episode e = with_subgoals(room_episode({1.5f, 3, 1.4f}, {5, 7, 1.4f}));
  ASSERT_GE(e.subgoals.size(), 4u);
  nav::ExpertAgent expert(&scene_.sdf);
  RecordOptions o = small_options();
  o.dart_sigma = 0.2f;
  const Flight f = record_flight(scene_, renderer_, e, expert, nullptr, o);
  Replay replay(f, o.image_size);
  EpisodeRunner runner(scene_, &renderer_, o.runner);
  runner.run(e, replay, GoalMode::kImage, 0);
  ASSERT_EQ(replay.shown.size(), f.steps.size());
  const size_t view = 16 * 16 * 3;
  int subgoals_seen = 0;
  for (size_t t = 0; t < f.steps.size(); ++t) {
    const size_t g = static_cast<size_t>(column(f, static_cast<int>(t), "subgoal"));
    subgoals_seen = std::max(subgoals_seen, static_cast<int>(g) + 1);
    const std::vector<uint8_t> stored(f.goal_views.begin() + g * view,
                                      f.goal_views.begin() + (g + 1) * view);
    ASSERT_EQ(replay.shown[t], stored) << "step " << t << ", subgoal " << g;
  }
  EXPECT_EQ(subgoals_seen, static_cast<int>(e.subgoals.size()));  // every one was shown
}

TEST_F(Recorder, InADaggerRoundTheLearnerFliesChunksAndTheExpertLabelsThem) {
  // The learner flies straight at the wall, away from the goal: the flight is kept to the contact.
  const Episode e = with_subgoals(room_episode({4, 5, 1.4f}, {2, 5, 1.4f}));
  nav::ExpertAgent expert(&scene_.sdf);
  ScriptedAgent learner({1.5f, 0.f, 0.f}, kChunkSize);
  RecordOptions o = small_options();
  o.beta = 0.f;
  o.learner_name = "scripted.pt";
  o.round = 2;
  const Flight crash = record_flight(scene_, renderer_, e, expert, &learner, o);
  EXPECT_EQ(crash.outcome.termination, Termination::kCollision);
  EXPECT_EQ(crash.steps.size(), static_cast<size_t>(crash.outcome.steps));
  EXPECT_EQ(crash.recording.round, 2);
  for (int t = 0; t < static_cast<int>(crash.steps.size()); ++t) {
    EXPECT_EQ(column(crash, t, "expert_flying"), 0.f);
    EXPECT_FLOAT_EQ(column(crash, t, "e_vx"), 1.5f);
  }
  // The expert labels where the goal is, not where the learner went.
  double disagreement = 0;
  for (int t = 0; t < static_cast<int>(crash.steps.size()); ++t)
    disagreement += std::abs(column(crash, t, "a_vx") - column(crash, t, "e_vx")) +
                    std::abs(column(crash, t, "a_yaw_rate") - column(crash, t, "e_yaw_rate"));
  EXPECT_GT(disagreement / crash.steps.size(), 0.5);

  o.beta = 0.5f;
  o.seed = 3;
  const Flight mixed = record_flight(scene_, renderer_, e, expert, &learner, o);
  int expert_rows = 0;
  for (int t = 0; t < static_cast<int>(mixed.steps.size()); ++t) {
    expert_rows += column(mixed, t, "expert_flying") > 0.5f;
    // Chunks of 7: who flies changes only at a chunk's start.
    if (t % kChunkSize != 0) {
      EXPECT_EQ(column(mixed, t, "expert_flying"), column(mixed, t - 1, "expert_flying")) << t;
    }
  }
  EXPECT_GT(expert_rows, 0);
  EXPECT_LT(expert_rows, static_cast<int>(mixed.steps.size()));
}

}  // namespace
}  // namespace skytopia::eval
