// `skytopia serve` as a user starts it: it prints its URL and token, answers on that port, and
// Ctrl-C stops it cleanly; a token can come from a file, and is then never printed; bad flags exit
// 2 naming them. Faults: killed with SIGKILL mid-flight, the next serve on the same file keeps the
// flight, marked incomplete; a file that is not a database is refused and left untouched.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "server/station/scene_assets.h"
#include "tests/server/cli/cli_test_util.h"
#include "tests/server/station/ws_test_client.h"

namespace {

namespace fs = std::filesystem;
using skytopia::testing::slurp;

class ServeCli : public skytopia::testing::CliTest {
 protected:
  // Starts `skytopia serve --port 0 --db ... <token_flag> <token_value>` with stdout in out(), and
  // waits for its URL line; returns the port (0 if it never came).
  int start(const char* token_flag, const std::string& token_value) {
    fs::remove(out());  // an earlier serve's URL must not be taken for this one's
    pid_ = fork();
    if (pid_ == 0) {
      const std::string cache = (dir_ / "cache").string();
      setenv("SKYTOPIA_CACHE_DIR", cache.c_str(), 1);
      if (!freopen(out().c_str(), "w", stdout)) _exit(3);
      const std::string db = (dir_ / "episodes.db").string();
      execl(SKYTOPIA_BIN, SKYTOPIA_BIN, "serve", "--port", "0", "--db", db.c_str(), token_flag,
            token_value.c_str(), nullptr);
      _exit(4);
    }
    for (int i = 0; i < 600; ++i) {
      std::smatch m;
      const std::string text = slurp(out());
      if (std::regex_search(text, m, std::regex("http://127\\.0\\.0\\.1:([0-9]+)")))
        return std::stoi(m[1]);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return 0;
  }
  // Ctrl-C, and the exit status it gives.
  int stop() {
    kill(pid_, SIGINT);
    int status = 0;
    EXPECT_EQ(waitpid(pid_, &status, 0), pid_);
    pid_ = -1;
    EXPECT_TRUE(WIFEXITED(status)) << status;
    return WEXITSTATUS(status);
  }
  // A test that failed before stop() still ends its server.
  void TearDown() override {
    if (pid_ > 0 && waitpid(pid_, nullptr, WNOHANG) == 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  static std::string role(int port, const std::string& token) {
    skytopia::server::testing::WsClient ws(port);
    ws.send(nlohmann::json{{"op", "hello"}, {"token", token}}.dump());
    return nlohmann::json::parse(ws.read())["role"];
  }
  fs::path out() const { return dir_ / "serve.out"; }
  pid_t pid_ = -1;
};

TEST_F(ServeCli, StartsAnswersAndStopsOnCtrlC) {
  const int port = start("--token", "tok");
  ASSERT_GT(port, 0) << slurp(out());
  EXPECT_NE(slurp(out()).find("operator token: tok"), std::string::npos);
  const auto config = skytopia::server::testing::http_get(port, "/api/config");
  EXPECT_EQ(nlohmann::json::parse(config.body())["default_scene"], "indoor-01");
  EXPECT_EQ(role(port, "tok"), "operator");
  EXPECT_EQ(role(port, "to"), "viewer");
  EXPECT_EQ(stop(), 0);
  EXPECT_NE(slurp(out()).find("shutting down"), std::string::npos);
}

TEST_F(ServeCli, ATokenFromAFileIsTheOperatorsAndIsNeverPrinted) {
  const fs::path file = dir_ / "token";
  std::ofstream(file) << "s3cret-Token_1\nthe rest is ignored\n";
  const int port = start("--token-file", file.string());
  ASSERT_GT(port, 0) << slurp(out());
  EXPECT_EQ(role(port, "s3cret-Token_1"), "operator");
  EXPECT_EQ(role(port, "s3cret-Token_"), "viewer");
  EXPECT_EQ(stop(), 0);
  EXPECT_EQ(slurp(out()).find("s3cret"), std::string::npos) << slurp(out());
  EXPECT_NE(slurp(out()).find(file.string()), std::string::npos);
}

// Two free cells of the scene's largest connected region far apart (its first and last, row by
// row): the start and goal of a flight long enough to be killed in the middle of.
std::array<nlohmann::json, 2> long_flight(int port) {
  const std::vector<Eigen::Vector2f> cells =
      skytopia::server::station::largest_region_cells(nlohmann::json::parse(
          skytopia::server::testing::http_get(port, "/api/scenes/indoor-01/map", "tok").body()));
  const auto at = [](const Eigen::Vector2f& c) { return nlohmann::json{c.x(), c.y(), 1.0}; };
  return {at(cells.front()), at(cells.back())};
}

TEST_F(ServeCli, AKilledServerLeavesItsEpisodesReadableAndTheFlightIncomplete) {
  int port = start("--token", "tok");
  ASSERT_GT(port, 0) << slurp(out());
  {
    skytopia::server::testing::WsClient ws(port);
    ws.send(nlohmann::json{{"op", "hello"}, {"token", "tok"}}.dump());
    ws.read();
    const auto [start_at, goal] = long_flight(port);
    ws.send(nlohmann::json{
        {"op", "fly"}, {"agent", "expert"}, {"start", start_at}, {"goal", goal}, {"speed", 1}}
                .dump());
    // Killed two seconds in, past the recorder's first batches of 50 steps.
    for (int step = 0; step < 100;) {
      bool binary = false;
      const std::string m = ws.read(&binary);
      if (binary) continue;
      const nlohmann::json j = nlohmann::json::parse(m);
      ASSERT_NE(j["op"], "error") << m;
      ASSERT_FALSE(j["op"] == "event" && j["kind"] == "ended") << "the flight was too short";
      if (j["op"] == "telemetry") step = j["step"];
    }
    kill(pid_, SIGKILL);
    ASSERT_EQ(waitpid(pid_, nullptr, 0), pid_);
    pid_ = -1;
  }
  // The next serve opens the same file, keeps the flight, and marks it incomplete.
  port = start("--token", "tok");
  ASSERT_GT(port, 0) << slurp(out());
  const nlohmann::json episodes =
      nlohmann::json::parse(skytopia::server::testing::http_get(port, "/api/episodes").body());
  ASSERT_EQ(episodes.size(), 1u) << episodes.dump();
  EXPECT_EQ(episodes[0]["state"], "incomplete");
  EXPECT_GE(episodes[0]["steps"].get<int>(), 50);  // at most the last batch is lost
  const int id = episodes[0]["id"];
  const nlohmann::json detail = nlohmann::json::parse(
      skytopia::server::testing::http_get(port, "/api/episodes/" + std::to_string(id)).body());
  EXPECT_EQ(detail["steps"].size(), episodes[0]["steps"].get<size_t>());
  EXPECT_EQ(stop(), 0);
}

TEST_F(ServeCli, RefusesADatabaseItCannotReadAndLeavesItAsItWas) {
  const fs::path db = dir_ / "not-a-database.db";
  const std::string garbage(4096, '\x5a');
  std::ofstream(db, std::ios::binary) << garbage;
  expect_bad_input("serve --port 0 --db '" + db.string() + "'", db.string());
  EXPECT_EQ(slurp(db), garbage);
}

TEST_F(ServeCli, BadFlagsExitTwoNamingThem) {
  expect_bad_input("serve --port 70000", "--port");
  expect_bad_input("serve --scene atlantis-01", "--scene");
  expect_bad_input("serve --agent pilot", "--agent");
  expect_bad_input("serve --token 'a b'", "--token");
  expect_bad_input("serve --token-file '" + (dir_ / "missing").string() + "'", "--token-file");
  expect_bad_input("serve --token t --token-file '" + (dir_ / "missing").string() + "'", "--token");
  expect_bad_input("serve --host not-an-address --port 0 --db '" + (dir_ / "e.db").string() + "'",
                   "--host");
}

}  // namespace
