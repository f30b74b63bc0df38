// The policy verbs as a user runs them: train (and resume), pretrain-encoder, probe, bench policy,
// and eval flying the trained weights through a real scene.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "engine/render/image_io.h"
#include "tests/policy/demo_fixture.h"
#include "tests/server/cli/cli_test_util.h"

namespace {

namespace fs = std::filesystem;
using skytopia::testing::Result;
using skytopia::testing::slurp;

constexpr const char* kTinyConfig = R"({
  "name": "tiny",
  "model": {"image_size": 16, "patch": 4, "width": 32, "layers": 1, "heads": 2,
            "queries_per_transition": 2, "control_queries": 4, "encoder_patch": 8,
            "encoder_width": 16, "encoder_layers": 1, "forward_layers": 1, "inverse_hidden": 16,
            "head_width": 32, "head_layers": 1},
  "train": {"batch": 4, "noise_samples": 2, "warmup": 2, "threads": 1, "checkpoint_every": 4}
})";

class PolicyCli : public skytopia::testing::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    config_ = write("tiny.json", kTinyConfig);
    demos_ = dir_ / "demos";
    skytopia::policy::testing::write_demonstrations(demos_.string(), 10, 40);
  }
  std::string train_args(int steps) {
    return "train --config '" + config_.string() + "' --data '" + demos_.string() + "' --out '" +
           (dir_ / "run").string() + "' --steps " + std::to_string(steps);
  }
  // One episode of indoor-01, in DIR/episodes.json.
  fs::path sample_episode() {
    const fs::path episodes = dir_ / "episodes.json";
    EXPECT_EQ(run("scene generate indoor-01").code, 0);
    EXPECT_EQ(run("episodes sample --scene indoor-01 --count 1 --seed 2 --out '" +
                  episodes.string() + "'")
                  .code,
              0);
    return episodes;
  }
  fs::path config_, demos_;
};

TEST_F(PolicyCli, HelpOnEveryVerb) {
  for (const std::string verb :
       {"train ", "pretrain-encoder ", "train-depth ", "probe ", "bench policy "}) {
    const Result r = run(verb + "--help");
    EXPECT_EQ(r.code, 0) << verb;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << verb << r.out;
  }
}

TEST_F(PolicyCli, TrainsResumesProbesAndFliesTheResult) {
  Result r = run(train_args(6));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("trained tiny: 6 steps (resumed at 0)"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("train tiny ["), std::string::npos) << r.err;     // the progress bar
  EXPECT_NE(r.err.find("f_phi is random"), std::string::npos) << r.err;  // no --encoder
  r = run(train_args(8));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("8 steps (resumed at 6)"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("f_phi is random"), std::string::npos) << r.err;  // said once, at the start
  const std::string log = slurp(dir_ / "run" / "loss.csv");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1 + 8) << log;  // 10 flights: none held out

  const fs::path encoder = dir_ / "enc" / "encoder.pt";  // its folder is made
  r = run("pretrain-encoder --config '" + config_.string() + "' --data '" + demos_.string() +
          "' --out '" + encoder.string() + "' --steps 4");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(encoder));

  r = run("probe --checkpoint '" + (dir_ / "run" / "checkpoint.pt").string() + "' --data '" +
          demos_.string() + "' --image-size 16 --windows 60 --encoder '" + encoder.string() +
          "' --splits 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| h_k alone | "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| yaw | "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2 splits"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" ± "), std::string::npos) << r.out;

  // The ceiling probe needs no policy; every other probe needs --checkpoint.
  r = run("probe --data '" + demos_.string() + "' --image-size 16 --windows 60 --ceiling");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| goal vector, true depth | "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(expert labels)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("| h_k alone | "), std::string::npos) << r.out;
  r = run("probe --data '" + demos_.string() +
          "' --image-size 16 --windows 60 --ceiling --labels "
          "reactive");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("(reactive labels)"), std::string::npos) << r.out;
  r = run("probe --data '" + demos_.string() + "' --image-size 16 --windows 60");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--checkpoint"), std::string::npos) << r.err;

  // The goal-input probe alone on the deployed checkpoint; the other probes refuse it.
  const std::string deployed = (dir_ / "run" / "deployed.pt").string();
  r = run("probe --checkpoint '" + deployed + "' --data '" + demos_.string() +
          "' --image-size 16 --windows 60 --goals");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| none (goal-free) | "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("| h_k alone | "), std::string::npos) << r.out;
  r = run("probe --checkpoint '" + deployed + "' --data '" + demos_.string() +
          "' --image-size 16 --windows 60");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("deployed"), std::string::npos) << r.err;

  r = run("bench policy --config '" + config_.string() + "' --iterations 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| deployed | point |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("deployment removes"), std::string::npos) << r.out;

  const fs::path episodes = sample_episode();
  r = run("eval --agent skytopia --checkpoint '" + (dir_ / "run" / "deployed.pt").string() +
          "' --episodes '" + episodes.string() +
          "' --modes point,image --seeds 0 --rtc 2 "
          "--max-steps 40 --out '" +
          (dir_ / "eval").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| tiny |"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir_ / "eval" / "episodes" / "tiny" / "image" / "seed0"));
  // The same weights as skytopia-map's pilot, flown toward the points of the bundled depth net's
  // map; the row takes the pilot's name.
  r = run("eval --agent skytopia-map --checkpoint '" + deployed + "' --episodes '" +
          episodes.string() + "' --modes point --seeds 0 --max-steps 20 --out '" +
          (dir_ / "guided").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| tiny-map |"), std::string::npos) << r.out;

  // A DAgger round flies the trained policy (β = 0: every chunk), and the expert labels it.
  const fs::path dagger = dir_ / "dagger";
  r = run("collect --scenes indoor-01 --per-scene 1 --round 1 --dagger '" + deployed +
          "' --beta 0 --modes image --max-steps 60 --hold 0,0 --threads 1 --out '" +
          dagger.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<skytopia::eval::FlightInfo> flown = skytopia::eval::list_flights(dagger);
  ASSERT_EQ(flown.size(), 1u);
  EXPECT_EQ(flown[0].key, "indoor-01/r1/0000");
  EXPECT_EQ(flown[0].recording.learner, deployed);
  EXPECT_EQ(flown[0].recording.mode, "image");
  const skytopia::eval::FlightSteps steps = skytopia::eval::read_steps(flown[0]);
  EXPECT_LE(steps.rows, 60);
  double disagreement = 0;
  for (int t = 0; t < steps.rows; ++t) {
    EXPECT_EQ(steps.at(t, skytopia::eval::demo_column("expert_flying")), 0.f) << t;
    disagreement += std::abs(steps.at(t, skytopia::eval::demo_column("a_vx")) -
                             steps.at(t, skytopia::eval::demo_column("e_vx")));
  }
  EXPECT_GT(disagreement, 0.0);  // the labels are the expert's, not what the learner flew
}

// train-depth holds out a scene, resumes, and its file flies as reactive-mono and map-mono and
// feeds the depth-rule probe.
TEST_F(PolicyCli, TrainsADepthNetThatReactiveMonoFliesBy) {
  const fs::path scenes = dir_ / "scenes";
  skytopia::policy::testing::write_demonstrations(scenes.string(), 10, 40, 0, 5);
  const fs::path net = dir_ / "depth" / "net.pt";  // its folder is made
  const std::string train = "train-depth --data '" + scenes.string() + "' --out '" + net.string() +
                            "' --image-size 32 --width 4 --threads 1 --steps ";
  Result r = run(train + "6");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("held-out scenes: indoor-05)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("depth net: 6 steps on 8 flights"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("train depth ["), std::string::npos) << r.err;  // the progress bar
  r = run(train + "9");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("resumed from step 6"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("depth net: 9 steps"), std::string::npos) << r.out;

  r = run("probe --checkpoint '" + net.string() + "' --data '" + scenes.string() +
          "' --image-size 32 --windows 20 --depth-rule");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("held-out scenes: 2 flights"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| predicted | "), std::string::npos) << r.out;

  const fs::path episodes = sample_episode();
  r = run("eval --agent reactive-mono --checkpoint '" + net.string() + "' --episodes '" +
          episodes.string() + "' --modes free --seeds 0 --max-steps 30 --out '" +
          (dir_ / "mono").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| reactive-mono |"), std::string::npos) << r.out;
  r = run("eval --agent map-mono --checkpoint '" + net.string() + "' --episodes '" +
          episodes.string() + "' --modes point --seeds 0 --max-steps 30 --pictures --out '" +
          (dir_ / "map").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| map-mono |"), std::string::npos) << r.out;
  size_t pictures = 0;  // its map beside each episode's results
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir_ / "map"))
    if (e.path().extension() == ".png") ++pictures;
  EXPECT_EQ(pictures, 1u);

  // What the net sees, beside the view and its true depth: three panels of the view's height.
  const std::string render = "scene render indoor-01 --pose 2,2,1.4,0 --size 64 --out '" +
                             (dir_ / "view.png").string() + "' --seen '" +
                             (dir_ / "seen.png").string() + "' --depth-net ";
  r = run(render + "'" + net.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const skytopia::render::Frame seen = skytopia::render::read_png((dir_ / "seen.png").string());
  EXPECT_EQ(seen.width, 3 * 64);
  EXPECT_EQ(seen.height, 64);
  fs::remove(dir_ / "view.png");
  r = run(render + "'" + config_.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(config_.string()), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "view.png"));  // refused before rendering

  // One scene cannot hold one out; another kind of file is no depth net.
  r = run("train-depth --data '" + demos_.string() + "' --out '" + (dir_ / "x.pt").string() +
          "' --steps 2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("at least two scenes"), std::string::npos) << r.err;
  r = run("eval --agent reactive-mono --checkpoint '" + config_.string() + "' --episodes '" +
          episodes.string() + "' --out '" + (dir_ / "bad").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(config_.string()), std::string::npos) << r.err;
}

TEST_F(PolicyCli, TrainsABaselineAndEvalFliesIt) {
  const fs::path bc = write("bc.json", R"({"name": "tiny-bc", "method": "bc",
    "model": {"image_size": 16}, "baseline": {"cnn_width": 4, "mlp_hidden": 16},
    "train": {"batch": 4, "warmup": 2, "threads": 1}})");
  const fs::path run_dir = dir_ / "bc_run";
  Result r = run("train --config '" + bc.string() + "' --data '" + demos_.string() + "' --out '" +
                 run_dir.string() + "' --steps 4");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("trained tiny-bc: 4 steps"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(run_dir / "loss.csv").substr(0, 40), "kind,step,lr,loss,act,grad_norm,seconds\n");
  const std::string deployed = (run_dir / "deployed.pt").string();

  const fs::path episodes = sample_episode();
  const std::string eval = "eval --episodes '" + episodes.string() +
                           "' --modes point,image,free --seeds 0 --max-steps 20 --out '" +
                           (dir_ / "eval").string() + "' --checkpoint '" + deployed + "'";
  r = run(eval + " --agent bc");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| tiny-bc |"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir_ / "eval" / "episodes" / "tiny-bc" / "free" / "seed0"));

  // A baseline's weights fly only under its own method, and it has no f_phi or real-time chunking.
  expect_bad_input(eval + " --agent skytopia", "bc_run");
  expect_bad_input(eval + " --agent bc --rtc 2", "--rtc");

  r = run("bench policy --config '" + bc.string() + "' --checkpoint '" + deployed +
          "' --iterations 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| tiny-bc | point |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| tiny-bc | image |"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("deployment removes"), std::string::npos) << r.out;
  expect_bad_input("train --config '" + bc.string() + "' --data '" + demos_.string() + "' --out '" +
                       (dir_ / "r").string() + "' --encoder '" + deployed + "'",
                   "--encoder");
}

TEST_F(PolicyCli, BadInputIsNamed) {
  expect_bad_input("train --config '" + (dir_ / "none.json").string() + "' --data '" +
                       demos_.string() + "' --out '" + (dir_ / "r").string() + "'",
                   "none.json");
  write("typo.json", R"({"model": {"widht": 8}})");
  expect_bad_input("train --config '" + (dir_ / "typo.json").string() + "' --data '" +
                       demos_.string() + "' --out '" + (dir_ / "r").string() + "'",
                   "model.widht");
  fs::create_directories(dir_ / "empty");
  expect_bad_input("train --config '" + config_.string() + "' --data '" +
                       (dir_ / "empty").string() + "' --out '" + (dir_ / "r").string() + "'",
                   "empty");
  const fs::path junk = write("junk.pt", "not a checkpoint");
  expect_bad_input("bench policy --checkpoint '" + junk.string() + "'", "junk.pt");
  // Refused before the pretraining runs: a folder as the file, and a file as the folder.
  expect_bad_input("pretrain-encoder --config '" + config_.string() + "' --data '" +
                       demos_.string() + "' --out '" + (dir_ / "empty").string() + "'",
                   "empty");
  expect_bad_input("pretrain-encoder --config '" + config_.string() + "' --data '" +
                       demos_.string() + "' --out '" + (junk / "encoder.pt").string() + "'",
                   "junk.pt/encoder.pt");
  expect_bad_input("eval --agent expert --checkpoint '" + junk.string() +
                       "' --episodes x.json --out '" + (dir_ / "e").string() + "'",
                   "--checkpoint");
  expect_bad_input("probe --checkpoint '" + junk.string() + "' --data '" + demos_.string() +
                       "' --depth --renderer bogus",
                   "--renderer");
  expect_bad_input(
      "probe --checkpoint '" + junk.string() + "' --data '" + demos_.string() + "' --splits 11",
      "--splits");
}

}  // namespace
