// Policy configs: defaults, the shipped files, strict keys and ranges, and the JSON round trip.
#include "policy/config.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "engine/core/error.h"
#include "policy/dataset.h"

namespace skytopia::policy {
namespace {

Config parse(const std::string& text) {
  return parse_config(nlohmann::json::parse(text), "c.json");
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PolicyConfig, DefaultsFollowThePaperWhereTheyCan) {
  const Config c = parse("{}");
  EXPECT_EQ(c.model.queries_per_transition, 8);
  EXPECT_EQ(c.model.control_queries, 32);
  EXPECT_EQ(c.model.flow_steps, 4);
  EXPECT_EQ(ModelConfig::kTransitions, 3);
  EXPECT_DOUBLE_EQ(c.train.lambda_fwd, 0.1);
  EXPECT_DOUBLE_EQ(c.train.lambda_inv, 0.1);
  EXPECT_DOUBLE_EQ(c.train.state_dropout, 0.3);
  EXPECT_EQ(c.train.noise_samples, 8);
  EXPECT_DOUBLE_EQ(c.train.goal_modes[2], 0.4);
  EXPECT_EQ(c.model.view_tokens(), 64);
}

TEST(PolicyConfig, RoundTripsThroughJson) {
  Config c = parse(R"({"name": "x", "model": {"head": "regression", "pooled_goal": true,
                       "width": 64}, "train": {"lambda_inv": 0, "goal_modes": [0, 0, 0, 1]}})");
  const Config back = parse_config(config_json(c), "again");
  EXPECT_EQ(config_json(back), config_json(c));
  EXPECT_EQ(back.model.head, HeadKind::kRegression);
  EXPECT_TRUE(back.model.pooled_goal);
  EXPECT_EQ(back.train.lambda_inv, 0);
}

TEST(PolicyConfig, RefusesTyposAndOutOfRangeValues) {
  EXPECT_NE(error_of(R"({"model": {"widht": 64}})").find("unknown key 'model.widht'"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"train": {"batch": 0}})").find("'train.batch'"), std::string::npos);
  EXPECT_NE(error_of(R"({"model": {"patch": 7}})").find("must divide"), std::string::npos);
  EXPECT_NE(error_of(R"({"model": {"head": "diffusion"}})").find("model.head"), std::string::npos);
  EXPECT_NE(error_of(R"({"train": {"goal_modes": [0.5, 0.5, 0.5, 0]}})").find("summing to 1"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"train": {"lr_action": "fast"}})").find("'train.lr_action'"),
            std::string::npos);
  EXPECT_NE(error_of(R"([1, 2])").find("must be an object"), std::string::npos);
  EXPECT_NE(error_of(R"({"method": "dqn"})").find("'method' must be one of skytopia, bc"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"baseline": {"cnn_width": 0}})").find("'baseline.cnn_width'"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"baseline": {"ensemble_stride": 8}})").find("'baseline.ensemble_stride'"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"baseline": {"unet_width": 12}})").find("'baseline.unet_width'"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"baseline": {"cem_population": 4, "cem_elites": 5}})")
                .find("'baseline.cem_elites'"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"baseline": {"memory_slots": 2}})").find("'baseline.memory_top_k'"),
            std::string::npos);
}

TEST(PolicyConfig, ABaselineIsAMethodWithItsOwnSizes) {
  const Config bc = read_config(std::string(SKYTOPIA_POLICY_CONFIGS) + "/bc.json");
  EXPECT_EQ(bc.method, "bc");
  const Config act = read_config(std::string(SKYTOPIA_POLICY_CONFIGS) + "/act.json");
  EXPECT_EQ(act.method, "act");
  EXPECT_EQ(act.baseline.ensemble_stride, 1);
  for (const char* method : {"nomad", "vint", "nwm", "navmorph"}) {
    const Config m = read_config(std::string(SKYTOPIA_POLICY_CONFIGS) + "/" + method + ".json");
    EXPECT_EQ(m.method, method);
    EXPECT_EQ(m.name, method);
  }
  EXPECT_EQ(parse("{}").method, "skytopia");
  const Config c = parse(R"({"method": "bc", "baseline": {"cnn_width": 8, "mlp_hidden": 64}})");
  EXPECT_EQ(c.baseline.cnn_width, 8);
  const Config back = parse_config(config_json(c), "again");
  EXPECT_EQ(back.method, "bc");
  EXPECT_EQ(back.baseline.mlp_hidden, 64);
}

TEST(PolicyConfig, TheShippedConfigsParseAndDifferOnlyInTheirSwitch) {
  const std::string dir = SKYTOPIA_POLICY_CONFIGS;
  const Config full = read_config(dir + "/skytopia.json");
  const Config wo_both = read_config(dir + "/skytopia_wo_fwd_inv.json");
  const Config wo_inv = read_config(dir + "/skytopia_wo_inv.json");
  const Config wo_fwd = read_config(dir + "/skytopia_wo_fwd.json");
  const Config pg = read_config(dir + "/skytopia_pg.json");
  const Config rh = read_config(dir + "/skytopia_rh.json");
  const Config goal_pose = read_config(dir + "/skytopia_goal_pose.json");
  const Config stacked = read_config(dir + "/skytopia_goal_pose_stacked.json");
  EXPECT_EQ(wo_both.train.lambda_fwd + wo_both.train.lambda_inv, 0);
  EXPECT_EQ(wo_inv.train.lambda_inv, 0);
  EXPECT_GT(wo_inv.train.lambda_fwd, 0);
  EXPECT_EQ(wo_fwd.train.lambda_fwd, 0);
  EXPECT_GT(wo_fwd.train.lambda_inv, 0);
  EXPECT_TRUE(pg.model.pooled_goal);
  EXPECT_EQ(rh.model.head, HeadKind::kRegression);
  EXPECT_EQ(full.train.lambda_goal, 0);  // G_χ is not the paper's: off unless a config sets it
  EXPECT_GT(goal_pose.train.lambda_goal, 0);
  EXPECT_EQ(goal_pose.train.lambda_fwd, full.train.lambda_fwd);
  EXPECT_EQ(goal_pose.train.lambda_inv, full.train.lambda_inv);
  EXPECT_FALSE(full.model.stacked_goal || goal_pose.model.stacked_goal);
  EXPECT_TRUE(stacked.model.stacked_goal);
  EXPECT_EQ(stacked.train.lambda_goal, goal_pose.train.lambda_goal);
  for (const Config* c : {&wo_both, &wo_inv, &wo_fwd, &pg, &rh, &goal_pose, &stacked}) {
    EXPECT_NE(c->name, full.name);
    EXPECT_EQ(c->model.width, full.model.width);
    EXPECT_EQ(c->train.steps, full.train.steps);
  }
}

TEST(PolicyConfig, TheVisionRecipesRowsDifferFromItOnlyInTheirSwitch) {
  const std::string dir = SKYTOPIA_POLICY_CONFIGS;
  const Config vision = read_config(dir + "/skytopia_vision.json");
  Config depth = read_config(dir + "/skytopia_vision_depth.json");
  Config paper_mix = read_config(dir + "/skytopia_vision_paper_mix.json");
  Config paper_head = read_config(dir + "/skytopia_vision_paper_head.json");
  EXPECT_EQ(vision.train.lambda_depth, 0);
  EXPECT_GT(depth.train.lambda_depth, 0);
  EXPECT_EQ(paper_mix.train.goal_modes, Config{}.train.goal_modes);  // the paper's defaults
  EXPECT_NE(vision.train.goal_modes, paper_mix.train.goal_modes);
  EXPECT_TRUE(vision.model.head_goal);
  EXPECT_FALSE(paper_head.model.head_goal);
  // Undo each switch, and the rest is the recipe's config.
  depth.train.lambda_depth = vision.train.lambda_depth;
  paper_mix.train.goal_modes = vision.train.goal_modes;
  paper_head.model.head_goal = true;
  for (Config* c : {&depth, &paper_mix, &paper_head}) {
    EXPECT_NE(c->name, vision.name);
    c->name = vision.name;
    c->description = vision.description;
    EXPECT_EQ(config_json(*c), config_json(vision));
  }
}

TEST(PolicyConfig, GoalVectorsPointAtTheGoalOrAlongTheFlownPath) {
  EXPECT_EQ(Config{}.train.goal_vectors, "goal");
  const Config pilot = read_config(std::string(SKYTOPIA_POLICY_CONFIGS) + "/skytopia_subgoal.json");
  EXPECT_EQ(pilot.train.goal_vectors, "subgoal");
  EXPECT_EQ(example_extras(pilot).subgoal_distance, 1.5f);
  EXPECT_EQ(example_extras(Config{}).subgoal_distance, 0.f);
  EXPECT_THROW(parse(R"({"train": {"goal_vectors": "waypoint"}})"), core::InputError);
  EXPECT_THROW(parse(R"({"train": {"subgoal_distance": 0}})"), core::InputError);
}

}  // namespace
}  // namespace skytopia::policy
