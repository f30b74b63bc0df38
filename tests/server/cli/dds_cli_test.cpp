// The DDS verbs as a user runs them: a sim-node flown by another process, and an evaluation
// spread over worker processes, one of which freezes and is killed.
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "tests/server/background_process.h"
#include "tests/server/cli/cli_test_util.h"

namespace skytopia::testing {
namespace {

using std::chrono::seconds;

class DdsCli : public CliTest {
 protected:
  // Episodes of the default scene, and the local evaluation every distributed one must equal.
  void SetUp() override {
    CliTest::SetUp();
    ASSERT_EQ(run("episodes sample --scene indoor-01 --count 2 --seed 3 --out '" +
                  (dir_ / "ep.json").string() + "'")
                  .code,
              0);
  }
  std::string eval_args(const std::string& out, const std::string& agent = "expert") {
    return "eval --agent " + agent + " --episodes '" + (dir_ / "ep.json").string() +
           "' --modes point,free --seeds 0,1 --out '" + (dir_ / out).string() + "'";
  }
  // Every per-episode file of `a` is in `b`, byte for byte, and nothing else is.
  void expect_same_results(const std::string& a, const std::string& b) {
    size_t files = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir_ / a / "episodes")) {
      if (!e.is_regular_file()) continue;
      const fs::path other = dir_ / b / fs::relative(e.path(), dir_ / a);
      ASSERT_TRUE(fs::exists(other)) << other;
      EXPECT_EQ(slurp(e.path()), slurp(other)) << other;
      ++files;
    }
    size_t theirs = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir_ / b / "episodes"))
      theirs += e.is_regular_file();
    EXPECT_EQ(files, 8u);
    EXPECT_EQ(theirs, files);
    EXPECT_EQ(slurp(dir_ / a / "table.md"), slurp(dir_ / b / "table.md"));
  }
};

TEST_F(DdsCli, HelpOnEveryVerb) {
  for (const char* verb : {"sim-node", "worker"}) {
    const Result r = run(std::string(verb) + " --help");
    EXPECT_EQ(r.code, 0) << verb;
    EXPECT_NE(r.out.find("--domain"), std::string::npos) << verb;
  }
  EXPECT_NE(run("eval --help").out.find("--workers"), std::string::npos);
  EXPECT_NE(run("serve --help").out.find("--vehicle"), std::string::npos);
}

TEST_F(DdsCli, BadArgumentsExitTwoNamingThem) {
  expect_bad_input(eval_args("x") + " --workers mpi", "--workers");
  expect_bad_input(eval_args("x") + " --vehicle ros:drone", "--vehicle");
  expect_bad_input(eval_args("x") + " --vehicle dds:9lives", "--vehicle");
  expect_bad_input(eval_args("x") + " --workers dds --vehicle dds:a", "--vehicle");
  expect_bad_input(eval_args("x") + " --workers dds --pictures", "--pictures");
  expect_bad_input("sim-node --name no/slash", "--name");
  expect_bad_input("worker --domain 231", "--domain");
  expect_bad_input("serve --vehicle udp:x --port 0", "--vehicle");
}

TEST_F(DdsCli, NoWorkerIsAClearError) {
  expect_bad_input(eval_args("none") + " --workers dds --domain 52 --worker-wait 2", "--workers");
}

TEST_F(DdsCli, ASimNodeIsFlownToTheGoalByAnotherProcess) {
  Background node(
      dir_, "node",
      {"sim-node", "--name", "t41", "--domain", "41", "--threads", "1", "--renderer", "cpu"});
  ASSERT_TRUE(node.wait_for("scene indoor-01", seconds(120))) << node.err();
  const Result remote = run("eval --agent expert --episodes '" + (dir_ / "ep.json").string() +
                            "' --modes point --seeds 0 --limit 1 --vehicle dds:t41 --domain 41 "
                            "--out '" +
                            (dir_ / "remote").string() + "'");
  ASSERT_EQ(remote.code, 0) << remote.err;
  const Result local =
      run("eval --agent expert --episodes '" + (dir_ / "ep.json").string() +
          "' --modes point --seeds 0 --limit 1 --out '" + (dir_ / "local").string() + "'");
  ASSERT_EQ(local.code, 0) << local.err;
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "local" / "episodes")) {
    if (!e.is_regular_file()) continue;
    const auto mine = nlohmann::json::parse(slurp(e.path()));
    const auto theirs =
        nlohmann::json::parse(slurp(dir_ / "remote" / fs::relative(e.path(), dir_ / "local")));
    EXPECT_EQ(theirs["termination"], "success");
    EXPECT_EQ(theirs["termination"], mine["termination"]);
    // The same flight up to float rounding: Odometry carries the velocity in the body frame.
    EXPECT_NEAR(theirs["metrics"]["ne"].get<double>(), mine["metrics"]["ne"].get<double>(), 1e-3);
    EXPECT_NEAR(theirs["steps"].get<int>(), mine["steps"].get<int>(), 2);
  }
  EXPECT_TRUE(node.running()) << node.err();
}

TEST_F(DdsCli, TwoWorkersGiveTheLocalResults) {
  // The bundled policy, short runs: each run renders and queries the network, so both workers
  // get work, and a learned agent must come out the same in three processes.
  const Result local = run(eval_args("local", "skytopia") + " --max-steps 60");
  ASSERT_EQ(local.code, 0) << local.err;
  Background a(dir_, "wa", {"worker", "--name", "wa", "--domain", "43"});
  Background b(dir_, "wb", {"worker", "--name", "wb", "--domain", "43"});
  ASSERT_TRUE(a.wait_for("waiting for jobs", seconds(30))) << a.err();
  ASSERT_TRUE(b.wait_for("waiting for jobs", seconds(30))) << b.err();
  const Result r =
      run(eval_args("workers", "skytopia") + " --max-steps 60 --workers dds --domain 43");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("8 episode runs"), std::string::npos) << r.out;
  expect_same_results("local", "workers");
  EXPECT_NE(a.out().find(" done"), std::string::npos) << "worker a ran nothing";
  EXPECT_NE(b.out().find(" done"), std::string::npos) << "worker b ran nothing";
}

TEST_F(DdsCli, AFrozenAndKilledWorkersJobCompletesElsewhere) {
  ASSERT_EQ(run(eval_args("local")).code, 0);
  // Worker a is alone when the evaluation starts: it takes the first job and hangs on it, and is
  // then killed, as a lost machine is. Worker b joins afterwards and flies every run.
  Background a(dir_, "wa", {"worker", "--name", "wa", "--domain", "44", "--stall-on", "1"});
  ASSERT_TRUE(a.wait_for("waiting for jobs", seconds(30))) << a.err();
  Background eval(dir_, "eval",
                  {"eval", "--agent", "expert", "--episodes", (dir_ / "ep.json").string(),
                   "--modes", "point,free", "--seeds", "0,1", "--out", (dir_ / "workers").string(),
                   "--workers", "dds", "--domain", "44", "--worker-timeout", "1.5"});
  ASSERT_TRUE(a.wait_for("stalling", seconds(60))) << a.out() << a.err() << eval.err();
  a.stop(SIGKILL);
  Background b(dir_, "wb", {"worker", "--name", "wb", "--domain", "44"});
  ASSERT_TRUE(eval.wait_for("8 episode runs", seconds(120))) << eval.out() << eval.err();
  EXPECT_EQ(WEXITSTATUS(eval.stop(0)), 0) << eval.err();
  const std::string err = eval.err();
  EXPECT_NE(err.find("worker wa is silent"), std::string::npos) << err;
  EXPECT_NE(err.find("1 job(s) handed out again"), std::string::npos) << err;
  expect_same_results("local", "workers");
}

}  // namespace
}  // namespace skytopia::testing
