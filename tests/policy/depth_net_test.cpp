// The monocular depth network: its shape and cost, its training on held-out scenes, the file it
// writes and resumes from, the depth-rule probe on it, and reactive-mono flying by it.
#include "policy/depth_net.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "engine/core/error.h"
#include "engine/nav/map_navigator.h"
#include "engine/nav/reactive_agent.h"
#include "policy/checkpoint.h"
#include "policy/dataset.h"
#include "policy/depth_training.h"
#include "policy/guided_agent.h"
#include "policy/mono_depth_agent.h"
#include "policy/probes.h"
#include "policy/reactive_labels.h"
#include "tests/policy/demo_fixture.h"

namespace skytopia::policy {
namespace {

namespace fs = std::filesystem;

TEST(DepthNet, MapsViewsToDepthsOfTheSameSizeInUnitRange) {
  DepthNet net(DepthNetConfig{.image_size = 32, .width = 4});
  const torch::Tensor d = net(torch::rand({3, 3, 32, 32}));
  EXPECT_EQ(d.sizes(), (std::vector<int64_t>{3, 32, 32}));
  EXPECT_GT(d.min().item<float>(), 0.f);
  EXPECT_LT(d.max().item<float>(), 1.f);
  EXPECT_THROW(DepthNet(DepthNetConfig{.image_size = 40}), core::InputError);
}

// Every convolution's weights times the pixels it writes, read off the built network.
TEST(DepthNet, ItsMultiplyAccumulatesAreItsConvolutionsWeightsTimesTheirOutputs) {
  for (const DepthNetConfig c : {DepthNetConfig{.image_size = 64, .width = 16},
                                 DepthNetConfig{.image_size = 32, .width = 5}}) {
    DepthNet net(c);
    const std::map<std::string, int> divisor = {
        {"full", 1},      {"half", 2},       {"quarter", 4}, {"eighth", 8}, {"sixteenth", 16},
        {"up_eighth", 8}, {"up_quarter", 4}, {"up_half", 2}, {"out", 2}};
    int64_t macs = 0;
    for (const auto& p : net->named_parameters()) {
      const std::string stage = p.key().substr(0, p.key().find('.'));
      if (p.value().dim() != 4) continue;  // batch norms and the output's bias
      const int64_t side = c.image_size / divisor.at(stage);
      macs += p.value().numel() * side * side;
    }
    EXPECT_EQ(depth_net_macs(c), macs) << c.image_size << " " << c.width;
  }
}

class DepthTraining : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = ::testing::TempDir() + "/depth_net_demos";
    testing::write_demonstrations(dir_, 10, 40, 0, /*scenes=*/5);
  }
  static std::string dir_;
  std::string out_ = ::testing::TempDir() + "/depth_net_test.pt";
  void SetUp() override { fs::remove(out_); }
  DepthTrainOptions options(int steps) const {
    return {.out = out_,
            .steps = steps,
            .batch = 16,
            .lr = 3e-3,
            .image_size = 32,
            .width = 4,
            .threads = 1,
            .save_every = 50,
            .validation_windows = 64};
  }
};
std::string DepthTraining::dir_;

TEST_F(DepthTraining, HoldsOutEveryFifthSceneAndBeatsThePerPixelMeanThere) {
  const std::vector<eval::FlightInfo> flights = eval::list_flights(dir_);
  EXPECT_EQ(held_out_scenes(flights), std::vector<std::string>{"indoor-05"});
  const DepthTrainSummary s = train_depth_net(flights, dir_, options(200));
  EXPECT_EQ(s.train_flights, 8);
  EXPECT_EQ(s.val_flights, 2);
  EXPECT_EQ(s.meta.step, 200);
  // The bar's column moves with the heading, which a per-pixel mean cannot follow.
  EXPECT_LT(s.meta.val_loss, 0.7 * s.meta.prior_loss)
      << s.meta.val_loss << " against " << s.meta.prior_loss;
  const DepthNetMeta m = read_depth_meta(out_);
  EXPECT_EQ(m.val_scenes, s.meta.val_scenes);
  EXPECT_DOUBLE_EQ(m.val_loss, s.meta.val_loss);
  EXPECT_EQ(m.data, dir_);
}

TEST_F(DepthTraining, ResumesFromItsFileAndRefusesOneOfAnotherShape) {
  const std::vector<eval::FlightInfo> flights = eval::list_flights(dir_);
  EXPECT_EQ(train_depth_net(flights, dir_, options(50)).meta.step, 50);
  const DepthTrainSummary s = train_depth_net(flights, dir_, options(80));
  EXPECT_EQ(s.resumed_from, 50);
  EXPECT_EQ(read_depth_meta(out_).step, 80);
  DepthTrainOptions wider = options(100);
  wider.width = 6;
  EXPECT_THROW(train_depth_net(flights, dir_, wider), core::InputError);
  EXPECT_EQ(read_depth_meta(out_).step, 80);  // left as it was
  const std::vector<eval::FlightInfo> one_scene(flights.begin(), flights.begin() + 1);
  EXPECT_THROW(train_depth_net(one_scene, dir_, options(10)), core::InputError);
}

TEST_F(DepthTraining, OtherFilesAreNotDepthNets) {
  EXPECT_FALSE(is_depth_net_file(out_));  // missing
  torch::serialize::OutputArchive other;
  other.write("meta", c10::IValue(std::string("{\"format\": \"skytopia-encoder-1\"}")));
  other.save_to(out_);
  EXPECT_FALSE(is_depth_net_file(out_));
  EXPECT_THROW(read_depth_meta(out_), core::InputError);
  EXPECT_THROW(MonoDepthAgent{out_}, core::InputError);
}

// A pilot that keeps what it was shown and answers one fixed command.
class RecordingPilot : public eval::Agent {
 public:
  std::string name() const override { return "pilot"; }
  void reset(const eval::Episode&, eval::GoalMode, uint64_t) override {}
  std::vector<physics::Command> act(const eval::Observation& o) override {
    seen.push_back(o);
    return {{0.1f, 0.2f, 0.3f}};
  }
  std::vector<eval::Observation> seen;
};

TEST_F(DepthTraining, TheDepthRuleProbeAndReactiveMonoFlyByThePrediction) {
  train_depth_net(eval::list_flights(dir_), dir_, options(60));
  const DemoDataset data(eval::list_flights(dir_), 32, {},
                         {.depth = true, .reactive_labels = true});
  const DepthRuleScores rule = depth_rule_probe(out_, data, 40);
  EXPECT_GT(rule.truth, 0.99);
  EXPECT_GT(rule.truth_free, 0.99);
  for (double s : {rule.predicted, rule.open, rule.predicted_free, rule.open_free})
    EXPECT_TRUE(std::isfinite(s) && s < 1) << s;
  const DemoDataset other_size(eval::list_flights(dir_), 16, {},
                               {.depth = true, .reactive_labels = true});
  EXPECT_THROW(depth_rule_probe(out_, other_size, 40), core::InputError);

  // The agent: the net's depth of the (256²) view, and the reactive rule's command on it.
  MonoDepthAgent agent(out_);
  EXPECT_EQ(agent.name(), "reactive-mono");
  EXPECT_FALSE(agent.uses_depth());
  const render::Frame small = testing::synthetic_view(0.4f, 1.f);
  render::Frame view = render::Frame::sized(256, 256, false, false);  // as the runner renders it
  for (int p = 0; p < 256 * 256; ++p)
    for (int k = 0; k < 3; ++k)
      view.rgb[p * 3 + k] = small.rgb[((p / 256 / 8) * 32 + p % 256 / 8) * 3 + k];
  eval::Observation obs;
  obs.image = &view;
  obs.point_goal = true;
  obs.state[6] = 3.f;  // the goal 3 m ahead, 1 m to the left
  obs.state[7] = 1.f;
  obs.state[9] = 1.f;  // level, heading along x
  const std::vector<physics::Command> chunk = agent.act(obs);
  ASSERT_EQ(chunk.size(), static_cast<size_t>(eval::kChunkSize));
  const render::Frame& seen = agent.last_depth();
  ASSERT_EQ(seen.width, 32);
  DepthNet net = load_depth_net(out_);
  std::vector<float> unit_view(3 * 32 * 32);
  resize_to_unit(view, 32, unit_view.data());
  const torch::Tensor expected =
      net(torch::from_blob(unit_view.data(), {1, 3, 32, 32}, torch::kFloat)).contiguous();
  const render::Frame expected_view = depth_view_from_units(expected.data_ptr<float>(), 32);
  EXPECT_EQ(seen.depth, expected_view.depth);
  nav::ReactiveOptions o;
  o.stride = 1;
  const physics::Command c = nav::reactive_command(expected_view, obs, o);
  for (const physics::Command& k : chunk) {
    EXPECT_FLOAT_EQ(k.vx, c.vx);
    EXPECT_FLOAT_EQ(k.vy, c.vy);
    EXPECT_FLOAT_EQ(k.yaw_rate, c.yaw_rate);
  }

  // With a map, the same depth goes to the map navigator, which starts its map at the first view.
  MonoDepthAgent mapping(out_, /*with_map=*/true);
  EXPECT_EQ(mapping.name(), "map-mono");
  mapping.reset({}, eval::GoalMode::kPoint, 0);
  const physics::Command mapped = mapping.act(obs).front();
  nav::MapOptions m;
  m.reactive = o;
  nav::MapNavigator navigator(m);
  const physics::Command planned = navigator.command(expected_view, obs);
  EXPECT_FLOAT_EQ(mapped.vx, planned.vx);
  EXPECT_FLOAT_EQ(mapped.vy, planned.vy);
  EXPECT_FLOAT_EQ(mapped.yaw_rate, planned.yaw_rate);

  // Guided, a pilot is given the navigator's aim on the same depth as its goal vector, stretched
  // to the plan's length; its own commands are flown.
  auto recorder = std::make_unique<RecordingPilot>();
  RecordingPilot* pilot = recorder.get();
  GuidedAgent guided(out_, std::move(recorder));
  EXPECT_EQ(guided.name(), "pilot-map");
  guided.reset({}, eval::GoalMode::kPoint, 0);
  const std::vector<physics::Command> flown = guided.act(obs);
  ASSERT_EQ(flown.size(), 1u);
  EXPECT_FLOAT_EQ(flown[0].yaw_rate, 0.3f);
  nav::MapNavigator reference(m);
  const std::optional<Eigen::Vector2f> aim =
      reference.aim(nav::obstacle_points(expected_view, nav::observed_attitude(obs), o), obs);
  ASSERT_TRUE(aim && reference.plan());
  const float length = std::max(aim->norm(), reference.plan()->length);
  ASSERT_EQ(pilot->seen.size(), 1u);
  const eval::Observation& given = pilot->seen[0];
  EXPECT_TRUE(given.point_goal);
  EXPECT_NEAR(given.state[6], aim->x() / aim->norm() * length, 1e-4f);
  EXPECT_NEAR(given.state[7], aim->y() / aim->norm() * length, 1e-4f);
  EXPECT_NEAR(given.state[8], obs.state[8], 1e-5f);
  EXPECT_TRUE(guided.picture().has_value());

  // Goal-free, the pilot is sent 4 m along the bearing the reactive rule flies.
  eval::Observation free = obs;
  free.point_goal = false;
  for (int i = 6; i < 9; ++i) free.state[i] = 0.f;
  guided.act(free);
  const physics::Command ruled = nav::reactive_command(expected_view, free, o);
  ASSERT_EQ(pilot->seen.size(), 2u);
  EXPECT_TRUE(pilot->seen[1].point_goal);
  EXPECT_NEAR(std::hypot(pilot->seen[1].state[6], pilot->seen[1].state[7]), 4.f, 1e-4f);
  if (std::hypot(ruled.vx, ruled.vy) > 1e-3f) {
    EXPECT_NEAR(std::atan2(pilot->seen[1].state[7], pilot->seen[1].state[6]),
                std::atan2(ruled.vy, ruled.vx), 1e-4f);
  }
}

}  // namespace
}  // namespace skytopia::policy
