// Training end to end on a tiny synthetic set: each loss goes down, a run resumes exactly where
// it stopped, and the learning-rate schedule has its shape.
#include "policy/trainer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include "engine/core/error.h"
#include "engine/core/rng.h"
#include "policy/checkpoint.h"
#include "policy/encoder_pretraining.h"
#include "policy/probes.h"
#include "tests/policy/demo_fixture.h"
#include "tests/policy/tiny_config.h"

namespace skytopia::policy {
namespace {

namespace fs = std::filesystem;

struct Row {
  std::string kind;
  int step;
  double loss, act, fwd, inv;
};

// loss.csv's header and its rows' cells.
std::pair<std::string, std::vector<std::vector<std::string>>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream cells(line);
    std::vector<std::string>& row = rows.emplace_back();
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(cell);
  }
  return {header, rows};
}

std::vector<Row> read_log(const std::string& path) {
  const auto [header, cells] = read_csv(path);
  EXPECT_EQ(header, "kind,step,lr,loss,act,fwd,inv,grad_norm,seconds");
  std::vector<Row> rows;
  for (const std::vector<std::string>& c : cells)
    rows.push_back({c[0], std::stoi(c[1]), std::stod(c[3]), std::stod(c[4]), std::stod(c[5]),
                    std::stod(c[6])});
  return rows;
}

// The mean of column `column` of loss.csv over its first and its last ten rows; checks the header
// and that there are `steps` rows.
std::pair<double, double> first_and_last(const std::string& path, const std::string& header,
                                         size_t column, size_t steps) {
  const auto [read_header, cells] = read_csv(path);
  EXPECT_EQ(read_header, header);
  std::vector<double> v;
  for (const std::vector<std::string>& row : cells) v.push_back(std::stod(row.at(column)));
  EXPECT_EQ(v.size(), steps);
  if (v.size() < 10) return {0, 0};
  return {std::accumulate(v.begin(), v.begin() + 10, 0.0) / 10,
          std::accumulate(v.end() - 10, v.end(), 0.0) / 10};
}

const std::string& demo_dir() {
  static const std::string dir = [] {
    const std::string d = ::testing::TempDir() + "/trainer_demos";
    testing::write_demonstrations(d, 2, 40);
    return d;
  }();
  return dir;
}

std::string run_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/" + name;
  fs::remove_all(d);
  return d;
}

TEST(Train, ATinyOverfitRunDrivesEveryLossDown) {
  const Config c = testing::tiny_config();
  const std::string out = run_dir("overfit");
  const TrainSummary s =
      train(c, {.data_dir = demo_dir(), .out_dir = out, .steps = 300, .holdout_every = 0});
  EXPECT_EQ(s.steps, 300);
  const std::vector<Row> rows = read_log(out + "/loss.csv");
  ASSERT_EQ(rows.size(), 300u);
  auto mean = [&](int from, int to, double Row::*field) {
    double sum = 0;
    for (int i = from; i < to; ++i) sum += rows[i].*field;
    return sum / (to - from);
  };
  const std::pair<const char*, double Row::*> losses[] = {
      {"act", &Row::act}, {"fwd", &Row::fwd}, {"inv", &Row::inv}};
  for (const auto& [name, f] : losses) {
    const double first = mean(0, 10, f), last = mean(290, 300, f);
    EXPECT_LT(last, 0.7 * first) << name << ": first " << first << " last " << last;
  }
  EXPECT_TRUE(fs::exists(out + "/deployed.pt"));
  EXPECT_EQ(read_meta(out + "/checkpoint.pt").step, 300);
}

TEST(Train, AnAblationSwitchesItsHeadOff) {
  Config c = testing::tiny_config();
  c.train.lambda_fwd = 0;
  c.train.lambda_inv = 0;
  const std::string out = run_dir("ablation");
  train(c, {.data_dir = demo_dir(), .out_dir = out, .steps = 5, .holdout_every = 0});
  for (const Row& r : read_log(out + "/loss.csv")) {
    EXPECT_EQ(r.fwd, 0);
    EXPECT_EQ(r.inv, 0);
    EXPECT_DOUBLE_EQ(r.loss, r.act);
  }
}

TEST(Train, TheGoalPoseHeadTrainsWhenItsLambdaIsSetAndOlderCheckpointsStillLoad) {
  Config c = testing::tiny_config();
  c.train.lambda_goal = 1;
  c.train.goal_modes = {0, 0, 0.5, 0.5};  // every example has a goal view to locate
  const std::string out = run_dir("goal_pose");
  train(c, {.data_dir = demo_dir(), .out_dir = out, .steps = 300, .holdout_every = 0});
  const auto [first, last] = first_and_last(
      out + "/loss.csv", "kind,step,lr,loss,act,fwd,inv,goal,grad_norm,seconds", 7, 300);
  EXPECT_LT(last, 0.7 * first) << "goal: first " << first << " last " << last;

  // A checkpoint from before G_χ existed (the same archive without "goal_head") loads, and every
  // other module comes back as it was saved.
  SkytopiaModel trained(c.model);
  load_checkpoint(out + "/checkpoint.pt", trained);
  torch::serialize::InputArchive saved;
  saved.load_from(out + "/checkpoint.pt");
  c10::IValue meta;
  ASSERT_TRUE(saved.try_read("meta", meta));
  torch::serialize::OutputArchive older;
  older.write("meta", meta);
  older.write("prediction_queries", trained->prediction_queries);
  const std::pair<const char*, torch::nn::Module*> modules[] = {
      {"backbone", trained->backbone.get()},
      {"head", trained->head.get()},
      {"encoder", trained->encoder.get()},
      {"forward_head", trained->forward_head.get()},
      {"inverse_head", trained->inverse_head.get()}};
  for (const auto& [key, module] : modules) {
    torch::serialize::OutputArchive nested;
    module->save(nested);
    older.write(key, nested);
  }
  const std::string older_path = out + "/older.pt";
  older.save_to(older_path);
  SkytopiaModel loaded(c.model);
  load_checkpoint(older_path, loaded);
  for (const auto& p : trained->named_parameters()) {
    if (p.key().starts_with("goal_head.") || p.key().starts_with("depth_head.")) continue;
    EXPECT_TRUE(torch::equal(p.value(), loaded->named_parameters()[p.key()])) << p.key();
  }

  // The goal-input probe reads G_χ back, and which goal view it is given reaches G_χ; the
  // deployed file, without G_χ, gives no such figure.
  const DemoDataset data(eval::list_flights(demo_dir()), c.model.image_size);
  const GoalProbeScores probed = goal_probe(out + "/checkpoint.pt", data, 64, 0);
  ASSERT_TRUE(probed.goal_pose);
  for (double e : {probed.goal_pose->image, probed.goal_pose->unrelated, probed.goal_pose->median})
    EXPECT_TRUE(std::isfinite(e) && e > 0) << e;
  EXPECT_NE(probed.goal_pose->image, probed.goal_pose->unrelated);
  EXPECT_FALSE(goal_probe(out + "/deployed.pt", data, 64, 0).goal_pose);
}

TEST(Train, TheDepthHeadLearnsTheViewsDepthWhenItsLambdaIsSet) {
  Config c = testing::tiny_config();
  c.train.lambda_depth = 1;
  const std::string out = run_dir("depth");
  train(c, {.data_dir = demo_dir(), .out_dir = out, .steps = 300, .holdout_every = 0});
  const auto [first, last] = first_and_last(
      out + "/loss.csv", "kind,step,lr,loss,act,fwd,inv,depth,grad_norm,seconds", 7, 300);
  EXPECT_LT(last, 0.5 * first) << "depth: first " << first << " last " << last;
  // Training only: the deployed file has no depth head, and loads as before.
  torch::serialize::InputArchive deployed;
  deployed.load_from(out + "/deployed.pt");
  torch::serialize::InputArchive nested;
  EXPECT_FALSE(deployed.try_read("depth_head", nested));
  EXPECT_TRUE(read_meta(out + "/deployed.pt").deployed);

  // The depth-rule probe flies the reactive rule on D_δ's depth; on the true depth it gives the
  // labels back, which checks its path.
  const DemoDataset data(eval::list_flights(demo_dir()), c.model.image_size, {},
                         {.depth = true, .reactive_labels = true});
  const DepthRuleScores rule = depth_rule_probe(out + "/checkpoint.pt", data, 40);
  EXPECT_EQ(rule.windows, 40);
  EXPECT_GT(rule.truth, 0.99);
  EXPECT_GT(rule.truth_free, 0.99);
  for (double s : {rule.predicted, rule.open, rule.predicted_free, rule.open_free})
    EXPECT_TRUE(std::isfinite(s) && s < 1) << s;
  EXPECT_THROW(depth_rule_probe(out + "/deployed.pt", data, 40), core::InputError);
  const DemoDataset expert_labels(eval::list_flights(demo_dir()), c.model.image_size, {},
                                  {.depth = true});
  EXPECT_THROW(depth_rule_probe(out + "/checkpoint.pt", expert_labels, 40), core::InputError);
}

TEST(Train, AResumedRunEqualsAnUninterruptedOne) {
  const Config c = testing::tiny_config();
  const std::string whole = run_dir("whole"), pieces = run_dir("pieces");
  train(c, {.data_dir = demo_dir(), .out_dir = whole, .steps = 30, .holdout_every = 0});
  train(c, {.data_dir = demo_dir(),
            .out_dir = pieces,
            .steps = 30,
            .stop_after = 20,
            .holdout_every = 0});
  EXPECT_EQ(read_meta(pieces + "/checkpoint.pt").step, 20);
  const TrainSummary s =
      train(c, {.data_dir = demo_dir(), .out_dir = pieces, .steps = 30, .holdout_every = 0});
  EXPECT_EQ(s.resumed_from, 20);

  SkytopiaModel a(c.model), b(c.model);
  load_checkpoint(whole + "/checkpoint.pt", a);
  load_checkpoint(pieces + "/checkpoint.pt", b);
  for (const auto& p : a->named_parameters())
    EXPECT_TRUE(torch::allclose(p.value(), b->named_parameters()[p.key()], 1e-5, 1e-6)) << p.key();
  const std::vector<Row> rows = read_log(pieces + "/loss.csv");
  ASSERT_EQ(rows.size(), 30u);
  for (int i = 0; i < 30; ++i) EXPECT_EQ(rows[i].step, i + 1);
}

TEST(Train, KeepsValidationFlightsApartAndLogsThem) {
  const std::string dir = ::testing::TempDir() + "/trainer_val_demos";
  testing::write_demonstrations(dir, 4, 20);
  const std::string out = run_dir("val");
  const TrainSummary s =
      train(testing::tiny_config(),
            {.data_dir = dir, .out_dir = out, .steps = 4, .eval_every = 2, .holdout_every = 2});
  EXPECT_EQ(s.train_flights, 2);
  EXPECT_EQ(s.val_flights, 2);
  int val_rows = 0;
  for (const Row& r : read_log(out + "/loss.csv")) val_rows += r.kind == "val";
  EXPECT_EQ(val_rows, 2);
  EXPECT_GT(s.val_of("act"), 0);
}

TEST(Train, RefusesARunOfAnotherConfigAndMissingData) {
  const std::string out = run_dir("other");
  train(testing::tiny_config(),
        {.data_dir = demo_dir(), .out_dir = out, .steps = 2, .holdout_every = 0});
  Config wider = testing::tiny_config();
  wider.model.width = 64;
  EXPECT_THROW(train(wider, {.data_dir = demo_dir(), .out_dir = out, .steps = 2}),
               core::InputError);
  EXPECT_NO_THROW(train(
      wider,
      {.data_dir = demo_dir(), .out_dir = out, .steps = 2, .fresh = true, .holdout_every = 0}));
  EXPECT_THROW(train(wider, {.data_dir = run_dir("empty"), .out_dir = run_dir("x"), .steps = 2}),
               core::InputError);
}

TEST(Train, InitStartsAFreshRunFromAnotherRunsWeights) {
  const Config c = testing::tiny_config();
  const std::string first = run_dir("init_from"), tuned = run_dir("init_to");
  train(c, {.data_dir = demo_dir(), .out_dir = first, .steps = 12, .holdout_every = 0});
  // With every learning rate zero the fine-tuned weights are exactly the ones it started from.
  Config frozen = c;
  frozen.train.lr_backbone = frozen.train.lr_action = frozen.train.lr_dynamics = 0;
  frozen.train.lr_min = 0;
  frozen.model.proprioception = true;
  const std::string init = first + "/checkpoint.pt";
  const TrainSummary s = train(
      frozen,
      {.data_dir = demo_dir(), .out_dir = tuned, .steps = 3, .holdout_every = 0, .init = init});
  EXPECT_EQ(s.resumed_from, 0);
  SkytopiaModel a(c.model), b(c.model);
  load_checkpoint(init, a);
  load_checkpoint(tuned + "/checkpoint.pt", b);
  for (const auto& p : a->named_parameters())
    EXPECT_TRUE(torch::equal(p.value(), b->named_parameters()[p.key()])) << p.key();
  const CheckpointMeta meta = read_meta(tuned + "/checkpoint.pt");
  EXPECT_EQ(meta.step, 3);
  EXPECT_EQ(meta.provenance["init"]["step"], 12);
  EXPECT_TRUE(meta.normalizer.proprioception);  // the config's switch, not the init's
  EXPECT_FALSE(read_meta(init).normalizer.proprioception);

  EXPECT_THROW(train(c, {.data_dir = demo_dir(),
                         .out_dir = run_dir("init_and_encoder"),
                         .steps = 2,
                         .encoder = "x.pt",
                         .init = init}),
               core::InputError);
  Config wider = c;
  wider.model.width = 64;
  EXPECT_THROW(
      train(wider,
            {.data_dir = demo_dir(), .out_dir = run_dir("init_wider"), .steps = 2, .init = init}),
      core::InputError);
}

TEST(PretrainEncoder, LowersItsLossAndTheTrainerKeepsItFrozen) {
  const Config c = testing::tiny_config();
  const DemoDataset data(eval::list_flights(demo_dir()), c.model.image_size);
  const std::string file = ::testing::TempDir() + "/encoder.pt";
  const EncoderPretrainSummary s =
      pretrain_encoder(c.model, data, {.out = file, .steps = 80, .batch = 8, .threads = 1});
  EXPECT_GT(s.mean_loss, 0);
  EXPECT_LT(s.last_loss, s.first_loss);
  EXPECT_LT(s.last_loss, s.mean_loss);  // the pooled states tell the flow apart

  const std::string out = run_dir("with_encoder");
  train(c,
        {.data_dir = demo_dir(), .out_dir = out, .steps = 3, .holdout_every = 0, .encoder = file});
  VideoEncoder pretrained(c.model);
  load_encoder(file, pretrained);
  SkytopiaModel trained(c.model);
  load_checkpoint(out + "/checkpoint.pt", trained);
  for (const auto& p : pretrained->named_parameters())
    EXPECT_TRUE(torch::equal(p.value(), trained->encoder->named_parameters()[p.key()])) << p.key();
  EXPECT_NE(read_meta(out + "/checkpoint.pt").provenance["encoder"], "random, frozen");

  Config other = c;
  other.model.encoder_width = 32;
  VideoEncoder mismatched(other.model);
  EXPECT_THROW(load_encoder(file, mismatched), core::InputError);
}

TEST(DepthProbe, ReadsADepthTheViewShowsAndNotOneItDoesNot) {
  const Config c = testing::tiny_config();
  const std::string demos = ::testing::TempDir() + "/probe_demos";
  testing::write_demonstrations(demos, 10, 60);  // probes need 10 flights
  const std::string out = run_dir("probe_run");
  train(c, {.data_dir = demos, .out_dir = out, .steps = 3, .holdout_every = 0});
  const DemoDataset data(eval::list_flights(demos), c.model.image_size);
  // The fixture's bright bar is near, the rest far: its column follows the heading in qw, qz.
  const DepthSource bar = [&](int flight, int step, int grid) {
    const eval::FlightSteps& s = data.flight_steps(flight);
    const float phase = 2 * std::atan2(s.at(step, 13), s.at(step, 10));
    const int column = (16 + static_cast<int>(std::lround(10 * std::sin(phase)))) * grid / 32;
    std::vector<float> d(static_cast<size_t>(grid) * grid, 2.f);
    for (int row = 0; row < grid; ++row) d[row * grid + column] = 0.f;
    return d;
  };
  const ProbeReport seen =
      run_probes(out + "/checkpoint.pt", data, {.windows = 200, .mlp_steps = 20, .depth = bar});
  ASSERT_TRUE(seen.has_depth);
  EXPECT_GT(seen.mean.depth_pixels, 0.5);
  EXPECT_GT(seen.mean.depth, 0.3);
  EXPECT_EQ(seen.sd.depth, 0);  // one split

  core::Rng noise(3);
  const DepthSource unseen = [&](int, int, int grid) {
    std::vector<float> d(static_cast<size_t>(grid) * grid);
    for (float& x : d) x = static_cast<float>(noise.uniform());
    return d;
  };
  const ProbeReport blind =
      run_probes(out + "/checkpoint.pt", data, {.windows = 200, .mlp_steps = 20, .depth = unseen});
  EXPECT_LT(blind.mean.depth, 0.1);
  EXPECT_LT(blind.mean.depth_pixels, 0.1);

  const DepthSource wrong = [](int, int, int) { return std::vector<float>(3, 1.f); };
  EXPECT_THROW(
      run_probes(out + "/checkpoint.pt", data, {.windows = 200, .mlp_steps = 20, .depth = wrong}),
      core::InputError);
  EXPECT_FALSE(
      run_probes(out + "/checkpoint.pt", data, {.windows = 200, .mlp_steps = 20}).has_depth);

  // Folds: every flight is held out once, and the scores spread over the folds.
  const ProbeReport folds = run_probes(
      out + "/checkpoint.pt", data, {.windows = 200, .mlp_steps = 20, .depth = bar, .splits = 4});
  EXPECT_EQ(folds.splits, 4);
  EXPECT_EQ(folds.train_windows + folds.test_windows, folds.windows);
  EXPECT_GT(folds.test_windows, 0);
  EXPECT_GT(folds.mean.depth, 0.3);
  EXPECT_GT(folds.sd.depth, 0);
  EXPECT_GT(folds.sd.aligned, 0);
  EXPECT_LT(folds.sd.depth, 0.5);
  for (int bad : {0, 11})
    EXPECT_THROW(
        run_probes(out + "/checkpoint.pt", data, {.windows = 200, .mlp_steps = 20, .splits = bad}),
        core::InputError);
}

TEST(CeilingProbe, TheMotionThatTheCommandsEchoExplainsMoreThanTheGoalVectorAlone) {
  const std::string demos = ::testing::TempDir() + "/ceiling_demos";
  testing::write_demonstrations(demos, 10, 60);  // probes need 10 flights
  // The fixture's state carries each step's command as its body velocity and yaw rate, so the
  // motion explains the chunk's first command exactly and the rest of it in part.
  const DemoDataset data(eval::list_flights(demos), 16, {}, {.depth = true});
  const CeilingScores c = ceiling_probe(data, {.windows = 300, .mlp_steps = 300});
  ASSERT_EQ(c.rows.size(), 9u);
  EXPECT_EQ(c.train_windows + c.test_windows, 300);
  EXPECT_GT(c.test_windows, 0);
  EXPECT_EQ(c.rows[0].input, "goal vector");
  EXPECT_EQ(c.rows[1].input, "goal vector, motion");
  for (const CeilingRow& r : c.rows)
    for (double s : {r.chunk, r.residual}) {
      EXPECT_TRUE(std::isfinite(s)) << r.input;
      EXPECT_LT(s, 1) << r.input;
    }
  EXPECT_GT(c.rows[1].chunk, c.rows[0].chunk + 0.2);
  // The residual is another target: the goal follower's command is taken out of it.
  EXPECT_NE(c.rows[0].residual, c.rows[0].chunk);

  const DemoDataset no_depth(eval::list_flights(demos), 16);
  EXPECT_THROW(ceiling_probe(no_depth, {.windows = 300}), core::InputError);
  EXPECT_THROW(ceiling_probe(data, {.windows = 10}), core::InputError);
}

TEST(GoalProbe, ScoresEachGoalInputTheSameOnTheFullAndTheDeployedCheckpoint) {
  const Config c = testing::tiny_config();
  const std::string out = run_dir("goal_probe");
  train(c, {.data_dir = demo_dir(), .out_dir = out, .steps = 30, .holdout_every = 0});
  const DemoDataset data(eval::list_flights(demo_dir()), c.model.image_size);
  const GoalProbeScores full = goal_probe(out + "/checkpoint.pt", data, 100, 0);
  EXPECT_EQ(full.windows, 100);
  EXPECT_FALSE(full.deployed);
  for (double s : {full.point, full.image, full.unrelated, full.none, full.blind}) {
    EXPECT_TRUE(std::isfinite(s));
    EXPECT_LT(s, 1);
  }
  // Each input reaches the policy: the goal vector, the goal view and which view it is.
  EXPECT_NE(full.point, full.none);
  EXPECT_NE(full.image, full.none);
  EXPECT_NE(full.image, full.unrelated);
  EXPECT_NE(full.point, full.blind);  // and the current view

  const GoalProbeScores deployed = goal_probe(out + "/deployed.pt", data, 100, 0);
  EXPECT_TRUE(deployed.deployed);
  EXPECT_DOUBLE_EQ(deployed.point, full.point);
  EXPECT_DOUBLE_EQ(deployed.image, full.image);
  EXPECT_DOUBLE_EQ(deployed.unrelated, full.unrelated);
  EXPECT_DOUBLE_EQ(deployed.none, full.none);
  EXPECT_DOUBLE_EQ(deployed.blind, full.blind);
  EXPECT_FALSE(full.goal_pose);  // G_χ did not train (λ_goal = 0)
  EXPECT_FALSE(deployed.goal_pose);
  // Other noise, other chunks.
  EXPECT_NE(goal_probe(out + "/checkpoint.pt", data, 100, 1).none, full.none);

  EXPECT_THROW(goal_probe(out + "/checkpoint.pt", data, 1, 0), core::InputError);
  const DemoDataset wrong_size(eval::list_flights(demo_dir()), c.model.image_size * 2);
  EXPECT_THROW(goal_probe(out + "/checkpoint.pt", wrong_size, 100, 0), core::InputError);
}

TEST(ScheduledLr, WarmsUpThenDecaysToTheFloor) {
  EXPECT_DOUBLE_EQ(scheduled_lr(1e-3, 1e-6, 10, 100, 0), 1e-4);
  EXPECT_DOUBLE_EQ(scheduled_lr(1e-3, 1e-6, 10, 100, 9), 1e-3);
  EXPECT_DOUBLE_EQ(scheduled_lr(1e-3, 1e-6, 10, 100, 10), 1e-3);
  EXPECT_NEAR(scheduled_lr(1e-3, 1e-6, 10, 100, 100), 1e-6, 1e-12);
  double previous = 1;
  for (int s = 10; s <= 100; ++s) {
    const double lr = scheduled_lr(1e-3, 1e-6, 10, 100, s);
    EXPECT_LE(lr, previous);
    previous = lr;
  }
}

}  // namespace
}  // namespace skytopia::policy
