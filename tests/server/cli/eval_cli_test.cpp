// `skytopia episodes sample` and `skytopia eval` as a user runs them: episode files in, Table 1
// out, and bad episodes reported by name while the rest of the run goes on.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/scene/catalogue.h"
#include "tests/server/cli/cli_test_util.h"

namespace {

namespace fs = std::filesystem;
using skytopia::testing::Result;
using skytopia::testing::slurp;

class EvalCli : public skytopia::testing::CliTest {
 protected:
  // Generates indoor-01 into this test's cache, so later commands print nothing about it.
  void generate() { ASSERT_EQ(run("scene generate indoor-01").code, 0); }
  fs::path sample(int count) {
    const fs::path f = dir_ / "episodes.json";
    const Result r = run("episodes sample --scene indoor-01 --count " + std::to_string(count) +
                         " --seed 4 --out '" + f.string() + "'");
    EXPECT_EQ(r.code, 0) << r.err;
    return f;
  }
  size_t count_files(const fs::path& root) {
    size_t n = 0;
    for (const auto& e : fs::recursive_directory_iterator(root)) n += e.is_regular_file();
    return n;
  }
};

TEST_F(EvalCli, HelpOnEveryVerb) {
  for (const std::string verb :
       {"episodes ", "episodes sample ", "eval ", "eval merge ", "collect "}) {
    const Result r = run(verb + "--help");
    EXPECT_EQ(r.code, 0) << verb;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << verb << r.out;
  }
}

TEST_F(EvalCli, SampleThenEvaluateWritesEveryEpisodeAndTheTables) {
  generate();
  const fs::path episodes = sample(3);
  const nlohmann::json j = nlohmann::json::parse(slurp(episodes));
  ASSERT_EQ(j["episodes"].size(), 3u);
  EXPECT_EQ(j["episodes"][0]["scene_id"], "indoor-01");

  const fs::path out = dir_ / "out";
  const Result r = run("eval --agent expert --episodes '" + episodes.string() +
                       "' --modes point,free --seeds 0,1 --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| expert |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("point SPL↑"), std::string::npos) << r.out;
  EXPECT_EQ(count_files(out / "episodes"), 3u * 2 * 2);
  const std::string csv = slurp(out / "table.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << csv;  // header, point, free
  const nlohmann::json table = nlohmann::json::parse(slurp(out / "table.json"));
  ASSERT_EQ(table["rows"].size(), 2u);
  EXPECT_EQ(table["rows"][0]["seeds"], 2);
  EXPECT_EQ(table["rows"][0]["episodes"], 6);
  EXPECT_EQ(table["rows"][0]["mean"]["sr"], 100.0);  // the privileged expert on its own episodes
  EXPECT_NE(r.err.find("eval expert"), std::string::npos);  // the progress bar
}

// Sampled episodes carry their difficulty and the catalogue version; a file of another version is
// refused before anything is written, and the frozen benchmark flies by name.
TEST_F(EvalCli, EpisodesCarryTheirDifficultyAndTheCatalogueVersionIsChecked) {
  generate();
  const fs::path episodes = sample(3);  // the default difficulty: hard
  nlohmann::json j = nlohmann::json::parse(slurp(episodes));
  EXPECT_EQ(j["catalogue_version"], skytopia::scene::kCatalogueVersion);
  for (const nlohmann::json& e : j["episodes"]) {
    const nlohmann::json& info = e["info"];
    EXPECT_TRUE(info["line_blocked"].get<bool>()) << info;
    EXPECT_TRUE(info["ratio"].get<double>() >= 1.3 ||
                info["angle_over_length"].get<double>() >= 0.3)
        << info;
    EXPECT_GT(info["min_clearance"].get<double>(), 0.0) << info;
  }
  Result r = run("episodes info '" + episodes.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("3 episodes (catalogue version " +
                       std::to_string(skytopia::scene::kCatalogueVersion) + ")"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("line blocked 100 %"), std::string::npos) << r.out;

  j["catalogue_version"] = skytopia::scene::kCatalogueVersion - 1;
  const fs::path old = dir_ / "old.json";
  std::ofstream(old) << j.dump();
  const fs::path out = dir_ / "out_old";
  r = run("eval --agent expert --episodes '" + old.string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("old.json: sampled on scene catalogue version"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out));

  const fs::path bench = dir_ / "bench";
  r = run("eval --agent goal-follower --benchmark ood --limit 2 --modes point --seeds 0 --out '" +
          bench.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(count_files(bench / "episodes"), 2u);
}

// The expert draws nothing from its seed, so eval flies seed 0 and copies it to seeds 1 and 2:
// the copies are byte for byte what flying them gives (--fly-every-seed, the reference).
TEST_F(EvalCli, ASeedlessAgentsLaterSeedsAreCopiesOfTheFlownOnes) {
  generate();
  const std::string eval = "eval --agent expert --episodes '" + sample(2).string() +
                           "' --modes point,free --seeds 0,1,2 --out '";
  const Result copied = run(eval + (dir_ / "copied").string() + "'");
  ASSERT_EQ(copied.code, 0) << copied.err;
  EXPECT_NE(copied.err.find("so 8 run(s) were copied"), std::string::npos) << copied.err;
  const Result flown = run(eval + (dir_ / "flown").string() + "' --fly-every-seed");
  ASSERT_EQ(flown.code, 0) << flown.err;
  EXPECT_EQ(flown.err.find("copied"), std::string::npos) << flown.err;
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "flown" / "episodes")) {
    if (!e.is_regular_file()) continue;
    ++files;
    const fs::path rel = fs::relative(e.path(), dir_ / "flown");
    EXPECT_EQ(slurp(dir_ / "copied" / rel), slurp(e.path())) << rel;
  }
  EXPECT_EQ(files, 2u * 2 * 3);
  EXPECT_EQ(slurp(dir_ / "copied" / "table.json"), slurp(dir_ / "flown" / "table.json"));
  // A perturbation is seeded: then every seed is flown.
  const Result perturbed = run(eval + (dir_ / "perturbed").string() + "' --perturb noise");
  ASSERT_EQ(perturbed.code, 0) << perturbed.err;
  EXPECT_EQ(perturbed.err.find("copied"), std::string::npos) << perturbed.err;
}

TEST_F(EvalCli, BadEpisodesAreNamedAndTheRestRun) {
  generate();
  nlohmann::json j = nlohmann::json::parse(slurp(sample(1)));
  nlohmann::json unknown = j["episodes"][0], inside = j["episodes"][0];
  unknown["episode_id"] = "nowhere/0001";
  unknown["scene_id"] = "nowhere-01";
  inside["episode_id"] = "indoor-01/in-floor";
  inside["start_position"][2] = 0.0;  // on the floor: inside the collision surface's radius
  nlohmann::json broken = {{"episode_id", "indoor-01/broken"}, {"scene_id", "indoor-01"}};
  j["episodes"].push_back(unknown);
  j["episodes"].push_back(inside);
  j["episodes"].push_back(broken);
  const fs::path file = write("mixed.json", j.dump());
  const fs::path out = dir_ / "out";
  const Result r = run("eval --episodes '" + file.string() + "' --modes point --seeds 0 --out '" +
                       out.string() + "'");
  EXPECT_EQ(r.code, 2) << r.err;
  for (const std::string id : {"nowhere/0001", "indoor-01/in-floor", "indoor-01/broken"})
    EXPECT_NE(r.err.find(id), std::string::npos) << id << " not named in:\n" << r.err;
  EXPECT_NE(r.err.find("inside an obstacle"), std::string::npos) << r.err;
  // The good episode still ran and is in the table.
  EXPECT_EQ(count_files(out / "episodes"), 1u);
  const nlohmann::json table = nlohmann::json::parse(slurp(out / "table.json"));
  EXPECT_EQ(table["rows"][0]["episodes"], 1);
}

TEST_F(EvalCli, BadArgumentsExitTwoNamingThem) {
  const fs::path notjson = write("bad.json", "{ this is not json");
  const std::string o = " --out '" + (dir_ / "o").string() + "'";
  expect_bad_input("eval --episodes '" + notjson.string() + "'" + o, "bad.json");
  expect_bad_input("eval --episodes '" + (dir_ / "missing.json").string() + "'" + o,
                   "missing.json");
  expect_bad_input("eval --agent nobody --episodes x.json" + o, "--agent");
  expect_bad_input("eval --modes fly --episodes x.json" + o, "--modes");
  expect_bad_input("eval --perturb fog --episodes x.json" + o, "--perturb");
  expect_bad_input("episodes sample --scene nowhere --out x.json", "nowhere");
  expect_bad_input("episodes sample --scene indoor-01 --count 0 --out x.json", "--count");
  expect_bad_input("episodes sample --scene indoor-01 --difficulty extreme --out x.json",
                   "--difficulty");
  expect_bad_input("episodes sample --split test --out x.json", "--split");
  expect_bad_input("episodes sample --split ood --scene indoor-01 --out x.json", "--scene");
  expect_bad_input("eval --benchmark hardest" + o, "--benchmark");
  expect_bad_input("episodes info '" + (dir_ / "missing.json").string() + "'", "missing.json");
  expect_bad_input("collect --split ood --out " + (dir_ / "d").string(), "--split");
  expect_bad_input("collect --scenes indoor-07 --out " + (dir_ / "d").string(), "OOD");
  expect_bad_input("collect --round 1 --dagger x.pt --learner pilot --out " + (dir_ / "d").string(),
                   "--dagger: only learned policies (--learner skytopia");
  expect_bad_input("eval --agent expert" + o, "--episodes");
  expect_bad_input("eval --agent expert --episodes x.json", "--out");
  for (const char* bad : {"3/3", "1/3x"})
    expect_bad_input(std::string("eval --agent expert --shard ") + bad + " --episodes x.json" + o,
                     "--shard");
}

// Shards 0/3, 1/3 and 2/3, merged, give the table of the unsharded run (issue: cluster batch runs).
TEST_F(EvalCli, ShardsMergedGiveTheUnshardedTable) {
  generate();
  const std::string run_all = "eval --agent expert --episodes '" + sample(1).string() +
                              "' --modes point,free --seeds 0,1 --out '";
  ASSERT_EQ(run(run_all + (dir_ / "whole").string() + "'").code, 0);
  std::string dirs;
  size_t files = 0;
  for (int i = 0; i < 3; ++i) {
    const fs::path part = dir_ / ("part" + std::to_string(i));
    const Result r = run(run_all + part.string() + "' --shard " + std::to_string(i) + "/3");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("shard " + std::to_string(i) + "/3"), std::string::npos) << r.out;
    files += count_files(part / "episodes");
    dirs += " '" + part.string() + "'";
  }
  EXPECT_EQ(files, 4u);  // 1 episode × 2 modes × 2 seeds, each flown by exactly one shard
  const Result r = run("eval merge" + dirs + " --out '" + (dir_ / "merged").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("more than one folder"), std::string::npos) << r.err;
  // The merged folder holds every shard's results, as the unsharded run's folder does.
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "whole" / "episodes")) {
    if (!e.is_regular_file()) continue;
    EXPECT_EQ(slurp(dir_ / "merged" / fs::relative(e.path(), dir_ / "whole")), slurp(e.path()));
  }
  EXPECT_EQ(count_files(dir_ / "merged" / "episodes"), 4u);
  const nlohmann::json whole = nlohmann::json::parse(slurp(dir_ / "whole" / "table.json"));
  const nlohmann::json merged = nlohmann::json::parse(slurp(dir_ / "merged" / "table.json"));
  ASSERT_EQ(merged["rows"].size(), whole["rows"].size());
  for (size_t i = 0; i < whole["rows"].size(); ++i) {
    const nlohmann::json &w = whole["rows"][i], &m = merged["rows"][i];
    EXPECT_EQ(m["agent"], w["agent"]);
    EXPECT_EQ(m["mode"], w["mode"]);
    EXPECT_EQ(m["episodes"], w["episodes"]);
    for (const auto& [metric, value] : w["mean"].items()) {
      if (value.is_null()) {
        EXPECT_TRUE(m["mean"][metric].is_null()) << metric;
      } else {
        EXPECT_NEAR(m["mean"][metric].get<double>(), value.get<double>(), 1e-9) << metric;
      }
    }
  }
}

TEST_F(EvalCli, MergeMakesOneTableOfSeveralRunsAndCountsAResultOnce) {
  generate();
  const fs::path episodes = sample(1);
  const fs::path a = dir_ / "a", b = dir_ / "b", merged = dir_ / "merged";
  for (const auto& [agent, out] : {std::pair{"expert", a}, std::pair{"goal-follower", b}})
    ASSERT_EQ(run(std::string("eval --agent ") + agent + " --episodes '" + episodes.string() +
                  "' --modes point --seeds 0,1 --out '" + out.string() + "'")
                  .code,
              0);
  Result r =
      run("eval merge '" + a.string() + "' '" + b.string() + "' --out '" + merged.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| expert |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| goal-follower |"), std::string::npos) << r.out;
  const nlohmann::json table = nlohmann::json::parse(slurp(merged / "table.json"));
  ASSERT_EQ(table["rows"].size(), 2u);  // two agents, one mode
  // Each agent's rows are exactly its own run's.
  const nlohmann::json own = nlohmann::json::parse(slurp(a / "table.json"));
  EXPECT_EQ(table["rows"][0], own["rows"][0]);

  r = run("eval merge '" + a.string() + "' '" + a.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("2 episode runs"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("2 result(s) appeared in more than one folder"), std::string::npos) << r.err;

  fs::create_directories(dir_ / "empty");
  expect_bad_input("eval merge '" + (dir_ / "empty").string() + "'", "empty");
  expect_bad_input("eval merge '" + (dir_ / "nowhere").string() + "'", "nowhere");
  fs::copy(a, dir_ / "broken", fs::copy_options::recursive);
  fs::path one;
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "broken" / "episodes"))
    if (e.is_regular_file()) one = e.path();
  write(fs::relative(one, dir_).string(), "{ not a result");
  expect_bad_input("eval merge '" + (dir_ / "broken").string() + "'", one.filename().string());
}

}  // namespace
