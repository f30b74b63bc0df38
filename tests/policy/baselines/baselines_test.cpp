// The baselines in flight: each flies as an Agent with commands of the right count in the training
// set's range, and checkpoints of one method are refused by another's loader. Pieces with a
// reference (ACT's ensemble, the DDPM step, ViNT's tracked waypoints, the context in flight, the
// FLOP count) are checked against it. Training runs are in baselines_training_test.cpp.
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
#include "tests/policy/baselines/baselines_fixture.h"

namespace skytopia::policy::baselines {
namespace {

using testing::demos;
using testing::expect_flies;
using testing::Query;
using testing::tiny;
using testing::trained;
using testing::untrained;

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

// Only NoMaD's diffusion and NWM's CEM draw from the seed; for the others two seeds give the same
// commands, which is what lets eval fly one seed of them for all (Agent::uses_seed).
TEST(Baselines, OnlyTheSamplingMethodsUseTheirSeed) {
  const Query q;
  for (const std::string method : {"bc", "act", "nomad", "vint", "nwm", "navmorph"}) {
    std::unique_ptr<eval::Agent> agent = make_learned_agent({.checkpoint = untrained(method)});
    const bool samples = method == "nomad" || method == "nwm";
    EXPECT_EQ(agent->uses_seed(), samples) << method;
    auto first_command = [&](uint64_t seed) {
      agent->reset({}, eval::GoalMode::kPoint, seed);
      return agent->act(q.at(eval::GoalMode::kPoint)).front();
    };
    const physics::Command a = first_command(1), b = first_command(2);
    const bool same = a.vx == b.vx && a.vy == b.vy && a.yaw_rate == b.yaw_rate;
    EXPECT_EQ(same, !samples) << method;
  }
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

TEST(Vint, FliesAWholeChunkInTheTrainingRangeInEveryMode) {
  expect_flies(untrained("vint"), "tiny-vint", kN);
}

// act() is the tracker on forward()'s waypoints, normalised: the two held together.
TEST(Vint, ItsCommandsAreTheTrackedWaypoints) {
  const Config c = tiny("vint");
  VintNetwork net(c);
  net.eval();
  torch::NoGradGuard no_grad;
  const Normalizer n = testing::wide_normalizer();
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

TEST(Navmorph, FliesAWholeChunkInTheTrainingRangeInEveryMode) {
  expect_flies(untrained("navmorph"), "tiny-navmorph", kN);
}

// The memory evolves: a write moves only the nearest slot, by memory_rate.
TEST(Navmorph, AWriteMovesOneSlot) {
  const Config c = tiny("navmorph");
  torch::manual_seed(4);
  NavmorphNetwork net(c);
  net.eval();
  torch::NoGradGuard no_grad;
  NavmorphNetwork::Memory m = net.initial(1);
  const torch::Tensor keys = m.keys.clone(), values = m.values.clone();
  net.step(&m, net.patches(torch::rand({1, 3, 16, 16})), torch::zeros({1, kN, kA}), false);
  const torch::Tensor moved = (m.keys - keys).abs().sum(2)[0] > 0;
  ASSERT_EQ(moved.sum().item<int64_t>(), 1);
  EXPECT_TRUE(((m.values - values).abs().sum(2)[0] > 0).equal(moved));
}

// Past-motion dropout: at history_dropout 1 no chunk reaches the loss; at 0 the chunks count.
// Evaluation (validation) never drops them.
TEST(Navmorph, HistoryDropoutZeroesTheChunksInTrainingOnly) {
  const int64_t n = 3;
  BatchTensors b;
  b.view = torch::rand({n, 3, 16, 16});
  b.context = torch::rand({n, 2, 3, 16, 16});
  b.state = torch::rand({n, kS});
  b.modes = torch::ones({n, 2});
  b.waypoints = torch::rand({n, 3, 2});
  BatchTensors moved = b;
  b.context_actions = torch::zeros({n, 2, kN, kA});
  moved.context_actions = torch::rand({n, 2, kN, kA}) * 2 - 1;
  auto loss = [](NavmorphNetwork& net, const BatchTensors& batch) {
    torch::manual_seed(9);  // the same posterior samples
    return net.losses(batch, TrainConfig{})[1].item<float>();
  };
  for (const double p : {0.0, 1.0}) {
    Config c = tiny("navmorph");
    c.baseline.history_dropout = p;
    torch::manual_seed(4);
    NavmorphNetwork net(c);
    torch::NoGradGuard no_grad;
    net.train();
    if (p == 1.0)
      EXPECT_EQ(loss(net, moved), loss(net, b));
    else
      EXPECT_NE(loss(net, moved), loss(net, b));
    net.eval();
    EXPECT_NE(loss(net, moved), loss(net, b)) << p;
  }
}

// In flight each query runs training's recurrence over the last `context` queries' views and
// the chunks flown after them; before there are enough, the first view with zero chunks stands
// in, as the dataset pads a flight's start. Reset forgets them.
TEST(Navmorph, InFlightEachQueryRunsTrainingsRecurrenceOverTheLastViews) {
  const Config c = tiny("navmorph");  // context 2
  torch::manual_seed(4);
  NavmorphNetwork net(c);
  net.eval();
  torch::NoGradGuard no_grad;
  const Normalizer n = testing::wide_normalizer();
  const Query q;
  const BatchTensors first = observation_tensors(q.at(eval::GoalMode::kPoint), 16, n);
  std::vector<BatchTensors> o(3, first);
  o[1].view = first.view.flip({3});
  o[2].view = first.view.flip({2});
  const torch::Tensor a = net.patches(o[0].view), b = net.patches(o[1].view),
                      cv = net.patches(o[2].view), zero = torch::zeros({1, kN, kA});
  auto reference = [&](const BatchTensors& obs, const std::vector<torch::Tensor>& views,
                       const std::vector<torch::Tensor>& chunks) {
    const NavmorphNetwork::Rollout r = net.roll_out(views, chunks, false);
    return tracked_chunk(net.waypoints(r.memory, r.read, obs), c.baseline.waypoint_spacing_s, n);
  };
  // Patches of a batch of one, as in flight, and of the same batch again: equal up to rounding.
  auto same = [](const torch::Tensor& x, const torch::Tensor& y) {
    return (x - y).abs().max().item<float>() < 1e-5f;
  };
  net.reset();
  const torch::Tensor c0 = net.act(o[0], n, nullptr);
  EXPECT_TRUE(same(c0, reference(o[0], {a, a, a}, {zero, zero})));
  const torch::Tensor c1 = net.act(o[1], n, nullptr);
  EXPECT_TRUE(same(c1, reference(o[1], {a, a, b}, {zero, c0.clamp(-1, 1)})));
  const torch::Tensor c2 = net.act(o[2], n, nullptr);
  EXPECT_TRUE(same(c2, reference(o[2], {a, b, cv}, {c0.clamp(-1, 1), c1.clamp(-1, 1)})));
  EXPECT_FALSE(same(c2, reference(o[2], {b, b, cv}, {zero, c1.clamp(-1, 1)})));
  net.reset();
  EXPECT_TRUE(same(net.act(o[2], n, nullptr), reference(o[2], {cv, cv, cv}, {zero, zero})));
}

}  // namespace
}  // namespace skytopia::policy::baselines
