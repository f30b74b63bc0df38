// The baselines: each overfits a tiny set through the shared training loop, and flies as an Agent
// with commands of the right count in the training set's range. Checkpoints of one method are
// refused by another's loader.
#include "policy/baselines/baselines.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/error.h"
#include "policy/baselines/act.h"
#include "policy/baselines/bc.h"
#include "policy/checkpoint.h"
#include "policy/skytopia_agent.h"
#include "policy/trainer.h"
#include "tests/policy/demo_fixture.h"
#include "tests/policy/tiny_config.h"

namespace skytopia::policy::baselines {
namespace {

namespace fs = std::filesystem;

Config tiny(const std::string& method) {
  Config c = policy::testing::tiny_config();
  c.name = "tiny-" + method;
  c.method = method;
  c.baseline.cnn_width = 4;
  c.baseline.mlp_hidden = 32;
  c.baseline.width = 16;
  c.baseline.layers = 1;
  c.baseline.heads = 2;
  c.baseline.latent = 4;
  return c;
}

const std::string& demos() {
  static const std::string dir = [] {
    const std::string d = ::testing::TempDir() + "/baseline_demos";
    policy::testing::write_demonstrations(d, 2, 40);
    return d;
  }();
  return dir;
}

// The mean of loss.csv's act column over training rows [from, to).
double mean_act(const std::string& log, int from, int to) {
  std::ifstream in(log);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("kind,step,lr,loss,act,", 0), 0u) << line;
  double sum = 0;
  int row = 0;
  while (std::getline(in, line)) {
    std::stringstream cells(line);
    std::string kind, step, lr, loss, act;
    for (std::string* c : {&kind, &step, &lr, &loss, &act}) std::getline(cells, *c, ',');
    if (kind == "train" && row >= from && row < to) sum += std::stod(act);
    row += kind == "train";
  }
  return sum / (to - from);
}

// Trains `method` on the tiny set (once per process) and returns its run folder.
std::string trained(const std::string& method, int steps) {
  const std::string out = ::testing::TempDir() + "/run_" + method;
  if (!fs::exists(out + "/deployed.pt"))
    train_policy(tiny(method),
                 {.data_dir = demos(), .out_dir = out, .steps = steps, .holdout_every = 0});
  return out;
}

// A fresh network of `method` saved as a deployed checkpoint, with a lopsided action range.
std::string untrained(const std::string& method) {
  const std::string path = ::testing::TempDir() + "/untrained_" + method + ".pt";
  torch::manual_seed(5);
  CheckpointMeta meta;
  meta.config = tiny(method);
  meta.normalizer.action_min = {-0.5f, -1.f, -0.8f};
  meta.normalizer.action_max = {2.5f, 1.f, 0.8f};
  meta.deployed = true;
  save_net(path, *make_network(meta.config), meta);
  return path;
}

struct Query {
  render::Frame view = policy::testing::synthetic_view(0.4f, 1.f);
  render::Frame goal = policy::testing::synthetic_view(1.2f, 2.f);
  eval::Observation at(eval::GoalMode mode) const {
    eval::Observation o;
    o.image = &view;
    o.image_goal = mode == eval::GoalMode::kImage;
    o.point_goal = mode == eval::GoalMode::kPoint;
    o.goal_image = o.image_goal ? &goal : nullptr;
    o.state[0] = 0.6f;
    o.state[6] = 3.f;
    o.state[9] = 1.f;
    return o;
  }
};

// Every command finite and within the training set's extrema, `per_query` of them per query.
void expect_flies(const std::string& checkpoint, const std::string& name, size_t per_query) {
  const CheckpointMeta meta = read_meta(checkpoint);
  std::unique_ptr<eval::Agent> agent = make_learned_agent({.checkpoint = checkpoint});
  EXPECT_EQ(agent->name(), name);
  const Query q;
  for (eval::GoalMode mode :
       {eval::GoalMode::kPoint, eval::GoalMode::kImage, eval::GoalMode::kFree}) {
    agent->reset({}, mode, 3);
    const std::vector<physics::Command> chunk = agent->act(q.at(mode));
    ASSERT_EQ(chunk.size(), per_query) << eval::goal_mode_name(mode);
    for (const physics::Command& c : chunk) {
      const float v[3] = {c.vx, c.vy, c.yaw_rate};
      for (int d = 0; d < kA; ++d) {
        EXPECT_TRUE(std::isfinite(v[d]));
        EXPECT_GE(v[d], meta.normalizer.action_min[d] - 1e-4f) << "dim " << d;
        EXPECT_LE(v[d], meta.normalizer.action_max[d] + 1e-4f) << "dim " << d;
      }
    }
  }
}

TEST(Bc, ATinyOverfitRunDrivesItsLossDown) {
  const std::string out = trained("bc", 200);
  const double first = mean_act(out + "/loss.csv", 0, 10),
               last = mean_act(out + "/loss.csv", 190, 200);
  EXPECT_LT(last, 0.6 * first) << "first " << first << " last " << last;
  EXPECT_EQ(read_meta(out + "/checkpoint.pt").config.method, "bc");
}

TEST(Bc, FliesAWholeChunkInTheTrainingRangeInEveryMode) {
  expect_flies(untrained("bc"), "tiny-bc", kN);
}

TEST(Bc, SeesTheGoalViewOnlyInImageGoalMode) {
  BcNetwork net(tiny("bc"));
  net.eval();
  torch::NoGradGuard no_grad;
  const Query q;
  const Normalizer n;
  BatchTensors with = observation_tensors(q.at(eval::GoalMode::kImage), 16, n);
  BatchTensors other = with;
  other.goal_view = with.goal_view.flip({3});
  EXPECT_FALSE(torch::allclose(net.forward(with), net.forward(other)));
  with.modes.zero_();
  other.modes.zero_();
  EXPECT_TRUE(torch::allclose(net.forward(with), net.forward(other)));
}

TEST(Act, ATinyOverfitRunDrivesItsLossDown) {
  const std::string out = trained("act", 200);
  const double first = mean_act(out + "/loss.csv", 0, 10),
               last = mean_act(out + "/loss.csv", 190, 200);
  EXPECT_LT(last, 0.7 * first) << "first " << first << " last " << last;
  std::ifstream log(out + "/loss.csv");
  std::string header;
  std::getline(log, header);
  EXPECT_EQ(header, "kind,step,lr,loss,act,kl,grad_norm,seconds");
}

TEST(Act, FliesOneEnsembledCommandPerQueryInTheTrainingRange) {
  expect_flies(untrained("act"), "tiny-act", 1);
}

TEST(Act, EnsemblesEveryChunkThatPredictedACommandOldestFirst) {
  Config c = tiny("act");
  c.baseline.ensemble_decay = 0.5;
  torch::manual_seed(3);
  ActNetwork net(c);
  net.eval();
  torch::NoGradGuard no_grad;
  const Query q;
  const Normalizer n;
  const BatchTensors first = observation_tensors(q.at(eval::GoalMode::kPoint), 16, n);
  BatchTensors second = first;
  second.view = first.view.flip({3});
  const torch::Tensor z = torch::zeros({1, c.baseline.latent});
  const torch::Tensor c1 = net.decode(first, z), c2 = net.decode(second, z);
  ASSERT_FALSE(torch::allclose(c1, c2));

  net.reset();
  EXPECT_TRUE(torch::allclose(net.act(first, nullptr)[0][0], c1[0][0]));
  const double w = std::exp(-0.5);
  EXPECT_TRUE(torch::allclose(net.act(second, nullptr)[0][0], (c1[0][1] + w * c2[0][0]) / (1 + w)));
  net.reset();  // a new episode forgets the old chunks
  EXPECT_TRUE(torch::allclose(net.act(second, nullptr)[0][0], c2[0][0]));
}

TEST(Baselines, ACheckpointFliesOnlyAsItsOwnMethod) {
  const std::string bc = untrained("bc");
  EXPECT_EQ(checkpoint_method(bc), "bc");
  EXPECT_THROW(SkytopiaAgent({.checkpoint = bc}), core::InputError);
  EXPECT_THROW(make_learned_agent({.checkpoint = bc, .rtc_frozen = 2}), core::InputError);
  const std::string out = ::testing::TempDir() + "/run_bc_encoder";
  EXPECT_THROW(
      train_policy(tiny("bc"), {.data_dir = demos(), .out_dir = out, .steps = 1, .encoder = bc}),
      core::InputError);
}

}  // namespace
}  // namespace skytopia::policy::baselines
