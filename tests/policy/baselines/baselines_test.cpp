// The baselines: each overfits a tiny set through the shared training loop, and flies as an Agent
// with commands of the right count in the training set's range. Checkpoints of one method are
// refused by another's loader. Pieces with a reference (ACT's ensemble, the DDPM step, ViNT's
// tracked waypoints, the context in flight) are checked against it.
#include "policy/baselines/baselines.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/error.h"
#include "engine/nav/waypoint_tracker.h"
#include "policy/baselines/act.h"
#include "policy/baselines/bc.h"
#include "policy/baselines/navmorph.h"
#include "policy/baselines/nomad.h"
#include "policy/baselines/nwm.h"
#include "policy/baselines/vint.h"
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
  c.baseline.unet_width = 8;
  c.baseline.waypoints = 3;
  if (method == "nomad" || method == "vint" || method == "navmorph") c.baseline.context = 2;
  c.baseline.cem_population = 16;
  c.baseline.cem_elites = 4;
  c.baseline.plan_chunks = 2;
  c.baseline.memory_slots = 6;
  c.baseline.memory_top_k = 2;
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

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) out.push_back(cell);
  return out;
}

// The mean of loss.csv's `term` column over training rows [from, to).
double mean_term(const std::string& log, const std::string& term, int from, int to) {
  std::ifstream in(log);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = cells(line);
  const size_t column = std::find(header.begin(), header.end(), term) - header.begin();
  EXPECT_LT(column, header.size()) << line;
  double sum = 0;
  int row = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> c = cells(line);
    if (c[0] == "train" && row >= from && row < to) sum += std::stod(c.at(column));
    row += c[0] == "train";
  }
  return sum / (to - from);
}

// Trains `method` on the tiny set for 200 steps and checks that `term` falls below `ratio` × its
// start (the mean of the first 10 rows against the last 10).
void expect_overfits(const std::string& method, const std::string& term, double ratio);

// Trains `method` on the tiny set (once per process) and returns its run folder.
std::string trained(const std::string& method, int steps) {
  const std::string out = ::testing::TempDir() + "/run_" + method;
  if (!fs::exists(out + "/deployed.pt"))
    train_policy(tiny(method),
                 {.data_dir = demos(), .out_dir = out, .steps = steps, .holdout_every = 0});
  return out;
}

void expect_overfits(const std::string& method, const std::string& term, double ratio) {
  const std::string log = trained(method, 200) + "/loss.csv";
  const double first = mean_term(log, term, 0, 10), last = mean_term(log, term, 190, 200);
  EXPECT_LT(last, ratio * first) << method << " " << term << ": first " << first << " last "
                                 << last;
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
  expect_overfits("bc", "act", 0.6);
  EXPECT_EQ(read_meta(trained("bc", 200) + "/checkpoint.pt").config.method, "bc");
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
  expect_overfits("act", "act", 0.7);
  std::ifstream log(trained("act", 200) + "/loss.csv");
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
  EXPECT_TRUE(torch::allclose(net.act(first, n, nullptr)[0][0], c1[0][0]));
  const double w = std::exp(-0.5);
  EXPECT_TRUE(
      torch::allclose(net.act(second, n, nullptr)[0][0], (c1[0][1] + w * c2[0][0]) / (1 + w)));
  net.reset();  // a new episode forgets the old chunks
  EXPECT_TRUE(torch::allclose(net.act(second, n, nullptr)[0][0], c2[0][0]));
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

namespace skytopia::policy::baselines {
namespace {

// The analytic count against the shapes the network produces: every convolution costs 2 × its
// output elements × input channels × kernel taps.
TEST(ResNet18, ItsFlopsCountEveryConvolutionAtTheShapesItMakes) {
  ResNet18 net(4, 6);
  torch::NoGradGuard no_grad;
  int64_t measured = 0;
  auto conv = [&](torch::nn::Conv2d& c, const torch::Tensor& x) {
    const torch::Tensor y = c(x);
    const auto k = c->options.kernel_size();
    measured += 2 * y.numel() * c->options.in_channels() * k->at(0) * k->at(1);
    return y;
  };
  torch::Tensor x = torch::relu(net->stem_norm(conv(net->stem, torch::rand({1, 6, 10, 10}))));
  for (const auto& module : *net->stages) {
    BasicBlockImpl& b = *module.get<BasicBlock>();
    conv(b.conv2, torch::relu(b.norm1(conv(b.conv1, x))));
    if (b.project) conv(b.project, x);
    x = b.forward(x);
  }
  EXPECT_EQ(x.size(2), 2);  // 10 → 5 → 3 → 2
  EXPECT_EQ(net->flops(10), measured);
}

TEST(Ddpm, TheScheduleRunsFromAlmostCleanToAlmostPureNoise) {
  const DdpmSchedule s(10);
  ASSERT_EQ(s.alpha_bar.size(), 10u);
  EXPECT_GT(s.alpha_bar[0], 0.95);
  EXPECT_LT(s.alpha_bar[9], 1e-3);
  for (int k = 1; k < 10; ++k) EXPECT_LT(s.alpha_bar[k], s.alpha_bar[k - 1]);
}

// With the true noise, one reverse step from q(x_k | x_0) lands on q(x_{k−1} | x_0): mean
// √ᾱ_{k−1}·x_0 and variance 1 − ᾱ_{k−1}. At k = 0 it returns x_0 itself.
TEST(Ddpm, AReverseStepWithTheTrueNoiseKeepsTheForwardMarginals) {
  const DdpmSchedule s(10);
  torch::manual_seed(1);
  const int64_t n = 200000;
  const torch::Tensor x0 = torch::full({n, 1, 1}, 0.6f);
  for (int k : {9, 5, 1}) {
    const torch::Tensor noise = torch::randn({n, 1, 1});
    const torch::Tensor xk = s.add_noise(x0, noise, torch::full({n}, k, torch::kLong));
    const torch::Tensor prev = s.reverse(xk, noise, k, torch::randn({n, 1, 1}));
    EXPECT_NEAR(prev.mean().item<double>(), std::sqrt(s.alpha_bar[k - 1]) * 0.6, 0.01) << k;
    EXPECT_NEAR(prev.var().item<double>(), 1 - s.alpha_bar[k - 1], 0.01) << k;
  }
  const torch::Tensor noise = torch::randn({4, 1, 1});
  const torch::Tensor x1 = s.add_noise(x0.slice(0, 0, 4), noise, torch::zeros({4}, torch::kLong));
  EXPECT_TRUE(torch::allclose(s.reverse(x1, noise, 0, {}), x0.slice(0, 0, 4), 1e-5, 1e-5));
}

TEST(Nomad, ATinyOverfitRunDrivesItsLossDown) {
  expect_overfits("nomad", "diffusion", 0.7);
  EXPECT_GT(mean_term(trained("nomad", 200) + "/loss.csv", "distance", 0, 10), 0.0);
}

TEST(Nomad, FliesAWholeChunkInTheTrainingRangeInEveryMode) {
  expect_flies(untrained("nomad"), "tiny-nomad", kN);
}

TEST(Nomad, TheSeedDecidesTheSample) {
  NomadNetwork net(tiny("nomad"));
  net.eval();
  torch::NoGradGuard no_grad;
  const BatchTensors o = observation_tensors(Query().at(eval::GoalMode::kPoint), 16, Normalizer());
  auto chunk = [&](uint64_t seed) {
    net.reset();
    core::Rng rng(seed);
    return net.act(o, Normalizer(), &rng);
  };
  EXPECT_TRUE(torch::equal(chunk(4), chunk(4)));
  EXPECT_FALSE(torch::equal(chunk(4), chunk(5)));
}

TEST(Vint, ATinyOverfitRunDrivesItsLossDown) { expect_overfits("vint", "waypoints", 0.6); }

TEST(Vint, FliesAWholeChunkInTheTrainingRangeInEveryMode) {
  expect_flies(untrained("vint"), "tiny-vint", kN);
}

// act() is the tracker on forward()'s waypoints, normalised: the two held together.
TEST(Vint, ItsCommandsAreTheTrackedWaypoints) {
  const Config c = tiny("vint");
  VintNetwork net(c);
  net.eval();
  torch::NoGradGuard no_grad;
  Normalizer n;
  n.action_min = {-3, -3, -2};
  n.action_max = {3, 3, 2};
  BatchTensors o = observation_tensors(Query().at(eval::GoalMode::kImage), 16, n);
  o.context = torch::rand({1, 2, 3, 16, 16});
  const torch::Tensor w = net.forward(o, o.context).first;
  std::vector<Eigen::Vector2f> path;
  for (int k = 0; k < 3; ++k) path.emplace_back(w[0][k][0].item<float>(), w[0][k][1].item<float>());
  const std::vector<physics::Command> expected = nav::track_waypoints(path, 0.2f, kN);
  const torch::Tensor chunk = net.act(o, n, nullptr);
  for (int i = 0; i < kN; ++i) {
    EXPECT_NEAR(n.action_from_unit(0, chunk[0][i][0].item<float>()), expected[i].vx, 1e-4f);
    EXPECT_NEAR(n.action_from_unit(1, chunk[0][i][1].item<float>()), expected[i].vy, 1e-4f);
    EXPECT_NEAR(n.action_from_unit(2, chunk[0][i][2].item<float>()), expected[i].yaw_rate, 1e-4f);
  }
}

// In flight the context is the earlier queries' views, the first view standing in before there
// are enough, as training repeats a flight's first frame; reset forgets them. The cached tokens
// give what forward() gives on the views themselves.
TEST(ContextEncoder, InFlightTheContextIsTheEarlierQueriesViews) {
  ContextEncoder encoder(tiny("vint"));
  encoder->eval();
  torch::NoGradGuard no_grad;
  const Query q;
  const BatchTensors first = observation_tensors(q.at(eval::GoalMode::kImage), 16, Normalizer());
  std::vector<BatchTensors> o(3, first);
  o[1].view = first.view.flip({3});
  o[2].view = first.view.flip({2});
  const torch::Tensor a = o[0].view, b = o[1].view, c = o[2].view;
  // The cached tokens came from batches of one, the reference's from one batch: equal up to
  // rounding.
  auto same = [](const torch::Tensor& x, const torch::Tensor& y) {
    return (x - y).abs().max().item<float>() < 1e-5f;
  };
  EXPECT_TRUE(same(encoder->flight(o[0]), encoder(o[0], torch::stack({a, a}, 1))));
  EXPECT_TRUE(same(encoder->flight(o[1]), encoder(o[1], torch::stack({a, a}, 1))));
  EXPECT_TRUE(same(encoder->flight(o[2]), encoder(o[2], torch::stack({a, b}, 1))));
  EXPECT_FALSE(same(encoder->flight(o[2]), encoder(o[2], torch::stack({a, b}, 1))));
  encoder->forget();
  EXPECT_TRUE(same(encoder->flight(o[2]), encoder(o[2], torch::stack({c, c}, 1))));
}

TEST(Nwm, ATinyOverfitRunDrivesItsLossesDown) {
  expect_overfits("nwm", "recon", 0.7);
  expect_overfits("nwm", "predict", 0.7);
}

TEST(Nwm, FliesAWholeChunkInTheTrainingRangeInEveryMode) {
  expect_flies(untrained("nwm"), "tiny-nwm", kN);
}

// CEM finds the commands whose imagined outcome is the goal: the goal latent is the roll-out of a
// known constant command, and the plan's mean converges to it.
TEST(Nwm, CemFindsTheCommandsThatLeadToTheGoalLatent) {
  Config c = tiny("nwm");
  c.baseline.cem_population = 256;
  c.baseline.cem_elites = 16;
  c.baseline.cem_iterations = 8;
  torch::manual_seed(2);
  NwmNetwork net(c);
  net.eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor latent = net.encode(torch::rand({1, 3, 16, 16}));
  const torch::Tensor target = torch::tensor({0.5f, -0.3f, 0.4f});
  const torch::Tensor chunks = target.view({1, 1, kA}).expand({2, kN, kA});
  const torch::Tensor goal = net.roll_out(latent, chunks);
  core::Rng rng(7);
  const torch::Tensor plan = net.plan(latent, goal, &rng);
  ASSERT_EQ(plan.sizes(), (std::vector<int64_t>{2, kA}));
  EXPECT_LT((plan - target).abs().max().item<float>(), 0.2f) << plan;
  // And a different goal gives a different plan.
  const torch::Tensor other = net.roll_out(latent, (-target).view({1, 1, kA}).expand({2, kN, kA}));
  EXPECT_GT((net.plan(latent, other, &rng) - target).abs().max().item<float>(), 0.3f);
}

TEST(Navmorph, ATinyOverfitRunDrivesItsLossDown) { expect_overfits("navmorph", "waypoints", 0.6); }

TEST(Navmorph, FliesAWholeChunkInTheTrainingRangeInEveryMode) {
  expect_flies(untrained("navmorph"), "tiny-navmorph", kN);
}

// The memory evolves: a write moves only the nearest slot, by memory_rate, and the state carries
// over from query to query in flight until reset.
TEST(Navmorph, AWriteMovesOneSlotAndFlightCarriesTheState) {
  const Config c = tiny("navmorph");
  torch::manual_seed(4);
  NavmorphNetwork net(c);
  net.eval();
  torch::NoGradGuard no_grad;
  NavmorphNetwork::Memory m = net.initial(1);
  const torch::Tensor keys = m.keys.clone();
  net.step(&m, torch::rand({1, 3, 16, 16}), torch::zeros({1, kN, kA}), false);
  const torch::Tensor moved = (m.keys - keys).abs().sum(2)[0] > 0;
  EXPECT_EQ(moved.sum().item<int64_t>(), 1);

  const Query q;
  const BatchTensors o = observation_tensors(q.at(eval::GoalMode::kPoint), 16, Normalizer());
  net.reset();
  const torch::Tensor first = net.act(o, Normalizer(), nullptr);
  const torch::Tensor second = net.act(o, Normalizer(), nullptr);
  EXPECT_FALSE(torch::allclose(first, second));  // the same view, a different state
  net.reset();
  EXPECT_TRUE(torch::allclose(net.act(o, Normalizer(), nullptr), first));
}

}  // namespace
}  // namespace skytopia::policy::baselines
