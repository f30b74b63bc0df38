// The Skytopia policy as an Agent: chunks in physical units, reproducible per seed, and real-time
// chunking that keeps the commands held back from the previous chunk.
#include "policy/skytopia_agent.h"

#include <gtest/gtest.h>

#include "engine/core/error.h"
#include "engine/eval/goal_follower.h"
#include "policy/checkpoint.h"
#include "tests/policy/demo_fixture.h"
#include "tests/policy/tiny_config.h"

namespace skytopia::policy {
namespace {

// A tiny deployed model with the flow-matching head, or the regression head (w/ RH); the same
// weights with a residual normaliser (ModelConfig::residual) for `residual`.
std::string make_checkpoint(HeadKind head, bool residual = false) {
  torch::manual_seed(5);
  CheckpointMeta meta;
  meta.config = testing::tiny_config();
  meta.config.model.head = head;
  meta.normalizer.action_min = {-0.5f, -1.f, -1.f};
  meta.normalizer.action_max = {2.5f, 1.f, 1.f};
  meta.normalizer.residual = meta.config.model.residual = residual;
  SkytopiaModel m(meta.config.model);
  torch::NoGradGuard no_grad;
  for (torch::Tensor& p : m->parameters()) p.add_(torch::randn_like(p) * 0.05);
  const std::string p = ::testing::TempDir() + "/agent_deployed_" +
                        (head == HeadKind::kFlow ? "flow" : "regression") +
                        (residual ? "_residual" : "") + ".pt";
  save_deployed(p, m, meta);
  return p;
}

const std::string& checkpoint() {
  static const std::string path = make_checkpoint(HeadKind::kFlow);
  return path;
}

struct Query {
  render::Frame view = testing::synthetic_view(0.4f, 1.f);
  render::Frame goal = testing::synthetic_view(1.2f, 2.f);
  eval::Observation at(int step, bool image_goal) const {
    eval::Observation o;
    o.step = step;
    o.image = &view;
    o.goal_image = image_goal ? &goal : nullptr;
    o.image_goal = image_goal;
    o.point_goal = !image_goal;
    o.state[6] = 3.f;
    o.state[9] = 1.f;
    return o;
  }
};

TEST(SkytopiaAgent, ActsInThePhysicalRangeAndReproducesPerSeed) {
  SkytopiaAgent agent({.checkpoint = checkpoint()});
  EXPECT_EQ(agent.name(), "tiny");
  Query q;
  for (bool image_goal : {false, true}) {
    agent.reset({}, image_goal ? eval::GoalMode::kImage : eval::GoalMode::kPoint, 7);
    const std::vector<physics::Command> a = agent.act(q.at(0, image_goal));
    ASSERT_EQ(a.size(), 7u);
    for (const physics::Command& c : a) {
      EXPECT_GE(c.vx, -0.5f);
      EXPECT_LE(c.vx, 2.5f);
      EXPECT_GE(c.yaw_rate, -1.f);
      EXPECT_LE(c.yaw_rate, 1.f);
    }
    agent.reset({}, eval::GoalMode::kPoint, 7);
    const std::vector<physics::Command> again = agent.act(q.at(0, image_goal));
    EXPECT_EQ(again[3].vx, a[3].vx);
    agent.reset({}, eval::GoalMode::kPoint, 8);
    EXPECT_NE(agent.act(q.at(0, image_goal))[3].vx, a[3].vx);
  }
  EXPECT_TRUE(agent.uses_seed());
}

// A residual model's chunk is relative to the goal follower's command, which the agent adds back.
TEST(SkytopiaAgent, AResidualModelFliesTheGoalFollowersCommandPlusItsChunk) {
  SkytopiaAgent plain({.checkpoint = checkpoint()});
  SkytopiaAgent residual({.checkpoint = make_checkpoint(HeadKind::kFlow, true)});
  Query q;
  for (bool image_goal : {false, true}) {
    const eval::Observation o = q.at(0, image_goal);
    const physics::Command base = eval::goal_follower_command(3.f, 0.f, !image_goal);
    plain.reset({}, eval::GoalMode::kPoint, 7);
    residual.reset({}, eval::GoalMode::kPoint, 7);
    const std::vector<physics::Command> a = plain.act(o), b = residual.act(o);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_FLOAT_EQ(b[i].vx, a[i].vx + base.vx) << i;
      EXPECT_FLOAT_EQ(b[i].vy, a[i].vy + base.vy) << i;
      EXPECT_FLOAT_EQ(b[i].yaw_rate, a[i].yaw_rate + base.yaw_rate) << i;
    }
  }
}

// The regression head (w/ RH) ignores the noise: eval may fly one seed for all (Agent::uses_seed).
TEST(SkytopiaAgent, TheRegressionHeadFliesEverySeedAlike) {
  SkytopiaAgent agent({.checkpoint = make_checkpoint(HeadKind::kRegression)});
  EXPECT_FALSE(agent.uses_seed());
  Query q;
  agent.reset({}, eval::GoalMode::kPoint, 7);
  const std::vector<physics::Command> a = agent.act(q.at(0, false));
  agent.reset({}, eval::GoalMode::kPoint, 8);
  const std::vector<physics::Command> b = agent.act(q.at(0, false));
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].vx, b[i].vx) << i;
    EXPECT_EQ(a[i].vy, b[i].vy) << i;
    EXPECT_EQ(a[i].yaw_rate, b[i].yaw_rate) << i;
  }
}

TEST(SkytopiaAgent, RealTimeChunkingKeepsTheHeldBackCommands) {
  SkytopiaAgent whole({.checkpoint = checkpoint()});
  SkytopiaAgent rtc({.checkpoint = checkpoint(), .rtc_frozen = 2});
  Query q;
  whole.reset({}, eval::GoalMode::kPoint, 3);
  rtc.reset({}, eval::GoalMode::kPoint, 3);
  const std::vector<physics::Command> chunk = whole.act(q.at(0, false));
  const std::vector<physics::Command> first = rtc.act(q.at(0, false));
  ASSERT_EQ(first.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_FLOAT_EQ(first[i].vx, chunk[i].vx);
  // The next chunk starts with the two commands the first one held back.
  const std::vector<physics::Command> second = rtc.act(q.at(5, false));
  ASSERT_EQ(second.size(), 5u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(second[i].vx, chunk[5 + i].vx, 1e-5);
    EXPECT_NEAR(second[i].yaw_rate, chunk[5 + i].yaw_rate, 1e-5);
  }
}

TEST(SkytopiaAgent, RefusesABadCheckpointOrOption) {
  EXPECT_THROW(SkytopiaAgent({.checkpoint = ::testing::TempDir() + "/none.pt"}), core::InputError);
  EXPECT_THROW(SkytopiaAgent({.checkpoint = checkpoint(), .rtc_frozen = 4}), core::InputError);
}

}  // namespace
}  // namespace skytopia::policy
