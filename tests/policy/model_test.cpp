// The policy's modules: shapes, the masks that make deployment exact, and checkpoints.
#include "policy/model.h"

#include <gtest/gtest.h>

#include <fstream>

#include "engine/core/error.h"
#include "policy/checkpoint.h"
#include "policy/deployed.h"
#include "policy/flops.h"
#include "tests/policy/tiny_config.h"

namespace skytopia::policy {
namespace {

constexpr int kB = 3;

struct Inputs {
  torch::Tensor view = torch::rand({kB, 3, 16, 16});
  torch::Tensor goal = torch::rand({kB, 3, 16, 16});
  torch::Tensor state = torch::randn({kB, 13});
  torch::Tensor modes = torch::tensor({1.f, 1.f, 0.f, 1.f, 1.f, 0.f}).view({kB, 2});
  torch::Tensor clip = torch::rand({kB, 8, 3, 16, 16});
};

// Every parameter nudged, so zero-initialised output layers do not make outputs trivially equal.
void randomise(torch::nn::Module& m) {
  torch::NoGradGuard no_grad;
  for (torch::Tensor& p : m.parameters()) p.add_(torch::randn_like(p) * 0.2);
}

TEST(SkytopiaModel, TensorShapes) {
  torch::manual_seed(0);
  const Config c = testing::tiny_config();
  SkytopiaModel m(c.model);
  Inputs in;
  const BackboneOutput z = m->backbone(in.view, in.goal, in.state, in.modes, m->prediction_queries);
  EXPECT_EQ(z.control.sizes(), (std::vector<int64_t>{kB, 4, 32}));
  EXPECT_EQ(z.prediction.sizes(), (std::vector<int64_t>{kB, 3 * 2, 32}));
  const torch::Tensor h = m->encoder(in.clip);
  EXPECT_EQ(h.sizes(), (std::vector<int64_t>{kB, 4, 4, 16}));
  const torch::Tensor next = m->forward_head(h.slice(1, 0, 3), z.prediction);
  EXPECT_EQ(next.sizes(), (std::vector<int64_t>{kB, 3, 4, 16}));
  EXPECT_EQ(m->inverse_head(h.slice(1, 0, 3), next).sizes(), (std::vector<int64_t>{kB, 6, 3}));
  const torch::Tensor v =
      m->head(torch::randn({kB, 7, 3}), torch::rand({kB}), z.control, in.state, in.modes);
  EXPECT_EQ(v.sizes(), (std::vector<int64_t>{kB, 7, 3}));
  EXPECT_EQ(m->goal_head(z.control).sizes(), (std::vector<int64_t>{kB, 3}));
  for (const torch::Tensor& p : m->encoder->parameters()) EXPECT_FALSE(p.requires_grad());
}

TEST(ForwardHead, AFutureWindowNeverChangesEarlierPredictions) {
  torch::manual_seed(1);
  const Config c = testing::tiny_config();
  ForwardHead f(c.model);
  randomise(*f);
  const torch::Tensor h = torch::randn({kB, 3, 4, 16});
  const torch::Tensor z = torch::randn({kB, 6, 32});
  const torch::Tensor base = f(h, z);
  torch::Tensor h2 = h.clone(), z2 = z.clone();
  h2.select(1, 2).add_(3.0);    // window 2's state
  z2.slice(1, 4, 6).add_(3.0);  // and its prediction tokens
  const torch::Tensor changed = f(h2, z2);
  EXPECT_TRUE(torch::allclose(changed.slice(1, 0, 2), base.slice(1, 0, 2), 1e-5, 1e-6));
  EXPECT_FALSE(torch::allclose(changed.select(1, 2), base.select(1, 2), 1e-3, 1e-3));
  // A change in window 0 does reach the later windows: the mask is causal, not block-diagonal.
  torch::Tensor h3 = h.clone();
  h3.select(1, 0).add_(3.0);
  EXPECT_FALSE(torch::allclose(f(h3, z).select(1, 2), base.select(1, 2), 1e-3, 1e-3));
}

TEST(Backbone, ControlTokensIgnoreThePredictionQueriesAndAMaskedGoal) {
  torch::manual_seed(2);
  const Config c = testing::tiny_config();
  SkytopiaModel m(c.model);
  randomise(*m);
  Inputs in;
  const torch::Tensor with =
      m->backbone(in.view, in.goal, in.state, in.modes, m->prediction_queries).control;
  const torch::Tensor without = m->backbone(in.view, in.goal, in.state, in.modes).control;
  EXPECT_TRUE(torch::allclose(with, without, 1e-5, 1e-6));
  // Example 2 has m^g = 0: its control tokens equal a pass with no goal view at all.
  const torch::Tensor no_goal = m->backbone(in.view.slice(0, 2, 3), torch::Tensor(),
                                            in.state.slice(0, 2, 3), in.modes.slice(0, 2, 3))
                                    .control;
  EXPECT_TRUE(torch::allclose(with.slice(0, 2, 3), no_goal, 1e-5, 1e-6));
  // …and the goal view does matter where m^g = 1.
  const torch::Tensor other_goal =
      m->backbone(in.view, torch::rand({kB, 3, 16, 16}), in.state, in.modes).control;
  EXPECT_FALSE(torch::allclose(other_goal.slice(0, 0, 1), with.slice(0, 0, 1), 1e-3, 1e-3));
}

TEST(Backbone, APooledGoalIsOneToken) {
  torch::manual_seed(3);
  Config c = testing::tiny_config();
  c.model.pooled_goal = true;
  Backbone b(c.model);
  randomise(*b);
  Inputs in;
  const torch::Tensor z = b(in.view, in.goal, in.state, in.modes).control;
  // Shuffling the goal's pixels between patches changes nothing pooled over every patch.
  const torch::Tensor flipped = torch::cat({in.goal.slice(2, 8, 16), in.goal.slice(2, 0, 8)}, 2);
  EXPECT_TRUE(torch::allclose(b(in.view, flipped, in.state, in.modes).control, z, 1e-4, 1e-5));
}

TEST(Backbone, AStackedGoalViewIsPatchifiedWithTheCurrentView) {
  torch::manual_seed(5);
  Config c = testing::tiny_config();
  Backbone plain(c.model);
  randomise(*plain);
  c.model.stacked_goal = true;
  Backbone stacked(c.model);
  // Every shared weight equal, and the stacked embedding blind to the current view's channels:
  // then the two backbones are the same function.
  {
    torch::NoGradGuard no_grad;
    for (const auto& p : plain->named_parameters()) stacked->named_parameters()[p.key()].copy_(*p);
    stacked->goal_patchify->weight.zero_();
    stacked->goal_patchify->weight.slice(1, 0, 3).copy_(plain->patchify->weight);
    stacked->goal_patchify->bias.copy_(plain->patchify->bias);
  }
  Inputs in;
  const torch::Tensor z = plain(in.view, in.goal, in.state, in.modes).control;
  EXPECT_TRUE(
      torch::allclose(stacked(in.view, in.goal, in.state, in.modes).control, z, 1e-5, 1e-6));
  // Seeing the current view's channels, the goal tokens change with it.
  {
    torch::NoGradGuard no_grad;
    stacked->goal_patchify->weight.slice(1, 3, 6).normal_(0, 0.2);
  }
  EXPECT_FALSE(
      torch::allclose(stacked(in.view, in.goal, in.state, in.modes).control, z, 1e-3, 1e-3));
}

TEST(Backbone, AConvStemGivesAsManyTokensAndSeesAcrossPatchBorders) {
  torch::manual_seed(7);
  Config c = testing::tiny_config();
  c.model.conv_stem = true;
  EXPECT_EQ(c.model.stem_channels(), (std::vector<int>{3, 16, 32}));  // patch 4: two halvings
  Backbone b(c.model);
  EXPECT_FALSE(b->patchify);
  Inputs in;
  const BackboneOutput z = b(in.view, in.goal, in.state, in.modes);
  EXPECT_EQ(z.view.sizes(), (std::vector<int64_t>{kB, c.model.view_tokens(), c.model.width}));
  // The last column of the first patch reaches the stem's cell of the second patch, which one
  // linear patch embedding never does.
  torch::NoGradGuard no_grad;
  torch::Tensor nudged = in.view.clone();
  nudged.select(3, 3).select(2, 0).add_(1.f);  // pixel (row 0, column 3) of every channel
  const torch::Tensor cell = b->stem->forward(in.view).select(3, 1).select(2, 0);
  EXPECT_FALSE(torch::allclose(b->stem->forward(nudged).select(3, 1).select(2, 0), cell));
  // Its FLOPs are the convolutions' in place of the patch embedding's.
  Config plain = testing::tiny_config();
  const int64_t patch_embedding = linear_flops(plain.model.view_tokens(), 3 * 4 * 4, 32);
  const int64_t convolutions = conv_flops(8 * 8, 3, 16, 9) + conv_flops(4 * 4, 16, 32, 9);
  EXPECT_EQ(query_flops(c.model, false).backbone_control -
                query_flops(plain.model, false).backbone_control,
            convolutions - patch_embedding);
  c.model.patch = 6;
  c.model.image_size = 24;
  EXPECT_THROW(parse_config(config_json(c), "c.json"), core::InputError);  // not a power of two
}

TEST(ActionHead, WithoutHeadGoalTheGoalReachesItOnlyThroughTheControlTokens) {
  torch::manual_seed(6);
  Config c = testing::tiny_config();
  Inputs in;
  const torch::Tensor x = torch::randn({kB, 7, 3}), tau = torch::rand({kB});
  const torch::Tensor control = torch::randn({kB, 4, 32});
  torch::Tensor other_goal = in.state.clone();
  other_goal.slice(1, 6, 9).normal_();
  const torch::Tensor other_modes = 1 - in.modes;
  for (const bool head_goal : {true, false}) {
    c.model.head_goal = head_goal;
    ActionHead head(c.model);
    randomise(*head);
    const torch::Tensor v = head(x, tau, control, in.state, in.modes);
    EXPECT_EQ(torch::allclose(head(x, tau, control, other_goal, other_modes), v), !head_goal);
    torch::Tensor other_speed = in.state.clone();
    other_speed.select(1, 0).add_(1);  // s_t itself always reaches the head
    EXPECT_FALSE(torch::allclose(head(x, tau, control, other_speed, in.modes), v));
  }
}

class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    torch::manual_seed(4);
    meta.config = testing::tiny_config();
    meta.normalizer.action_min = {-2, -1, -0.5f};
    meta.normalizer.action_max = {2, 1, 0.5f};
    meta.normalizer.state_mean[0] = 0.3f;
    meta.step = 17;
    meta.provenance = {{"data", "synthetic"}};
    model = SkytopiaModel(meta.config.model);
    randomise(*model);
  }
  std::string path(const std::string& name) { return ::testing::TempDir() + "/" + name; }
  CheckpointMeta meta;
  SkytopiaModel model{nullptr};
};

TEST_F(CheckpointTest, RoundTripsWeightsAndMeta) {
  save_checkpoint(path("full.pt"), model, meta);
  const CheckpointMeta back = read_meta(path("full.pt"));
  EXPECT_EQ(back.step, 17);
  EXPECT_FALSE(back.deployed);
  EXPECT_EQ(back.normalizer.action_min, meta.normalizer.action_min);
  EXPECT_EQ(back.normalizer.state_mean, meta.normalizer.state_mean);
  EXPECT_EQ(config_json(back.config), config_json(meta.config));
  EXPECT_EQ(back.provenance["data"], "synthetic");
  torch::manual_seed(99);
  SkytopiaModel other(meta.config.model);
  load_checkpoint(path("full.pt"), other);
  const auto a = model->named_parameters(), b = other->named_parameters();
  ASSERT_EQ(a.size(), b.size());
  for (const auto& p : a) EXPECT_TRUE(torch::equal(p.value(), b[p.key()])) << p.key();
}

TEST_F(CheckpointTest, TheDeployedModelActsAsTheFullModelsControlPath) {
  save_checkpoint(path("full2.pt"), model, meta);
  save_deployed(path("deployed.pt"), model, meta);
  EXPECT_TRUE(read_meta(path("deployed.pt")).deployed);
  DeployedPolicy from_full = DeployedPolicy::load(path("full2.pt"));
  DeployedPolicy deployed = DeployedPolicy::load(path("deployed.pt"));
  EXPECT_LT(deployed.backbone()->parameters().size() + deployed.head()->parameters().size(),
            model->parameters().size());
  torch::NoGradGuard no_grad;
  Inputs in;
  const torch::Tensor noise = torch::randn({kB, 7, 3});
  const torch::Tensor full = control_chunk(model, in.view, in.goal, in.state, in.modes, noise);
  EXPECT_GT(full.abs().max().item<float>(), 1e-3);
  EXPECT_TRUE(torch::allclose(deployed.chunk(in.view, in.goal, in.state, in.modes, noise), full,
                              1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(from_full.chunk(in.view, in.goal, in.state, in.modes, noise), full,
                              1e-5, 1e-6));
  // A point-goal query without a goal view, as the agent makes it.
  const torch::Tensor modes = torch::tensor({1.f, 0.f}).view({1, 2});
  EXPECT_TRUE(torch::allclose(deployed.chunk(in.view.slice(0, 0, 1), torch::Tensor(),
                                             in.state.slice(0, 0, 1), modes, noise.slice(0, 0, 1)),
                              control_chunk(model, in.view.slice(0, 0, 1), in.goal.slice(0, 0, 1),
                                            in.state.slice(0, 0, 1), modes, noise.slice(0, 0, 1)),
                              1e-5, 1e-6));
}

TEST_F(CheckpointTest, RefusesWhatIsNotACheckpoint) {
  save_deployed(path("deployed2.pt"), model, meta);
  SkytopiaModel other(meta.config.model);
  EXPECT_THROW(load_checkpoint(path("deployed2.pt"), other), core::InputError);
  {
    std::ofstream junk(path("junk.pt"));
    junk << "not a checkpoint";
  }
  EXPECT_THROW(read_meta(path("junk.pt")), core::InputError);
  EXPECT_THROW(read_meta(path("missing.pt")), core::InputError);
  Config wider = meta.config;
  wider.model.width = 64;
  SkytopiaModel mismatched(wider.model);
  save_checkpoint(path("full3.pt"), model, meta);
  EXPECT_THROW(load_checkpoint(path("full3.pt"), mismatched), core::InputError);
}

}  // namespace
}  // namespace skytopia::policy
