// `skytopia serve` as a user starts it: it prints its URL and token, answers on that port, and
// Ctrl-C stops it cleanly; a token can come from a file, and is then never printed; bad flags exit
// 2 naming them. Faults: killed with SIGKILL mid-flight or mid-comparison, the next serve on the
// same file keeps the runs, the interrupted one marked incomplete; a full disk ends the flight
// with an error and loses nothing recorded before; a file that is not a database is refused and
// left untouched. After each fault, SQLite's integrity_check passes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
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
using nlohmann::json;
using skytopia::server::testing::http_get;
using skytopia::server::testing::WsClient;
using skytopia::testing::slurp;

class ServeCli : public skytopia::testing::CliTest {
 protected:
  // Starts `skytopia serve --port 0 --db DB <token_flag> <token_value>` with stdout in out(), and
  // waits for its URL line; returns the port (0 if it never came). DB defaults to db().
  int start(const char* token_flag, const std::string& token_value, fs::path db = {},
            const std::vector<std::string>& more = {}) {
    if (db.empty()) db = this->db();
    fs::remove(out());  // an earlier serve's URL must not be taken for this one's
    pid_ = fork();
    if (pid_ == 0) {
      const std::string cache = (dir_ / "cache").string();
      setenv("SKYTOPIA_CACHE_DIR", cache.c_str(), 1);
      if (!freopen(out().c_str(), "w", stdout)) _exit(3);
      if (!freopen(err().c_str(), "w", stderr)) _exit(3);
      std::vector<std::string> args = {SKYTOPIA_BIN, "serve",     "--port",   "0",
                                       "--db",       db.string(), token_flag, token_value};
      args.insert(args.end(), more.begin(), more.end());
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(SKYTOPIA_BIN, argv.data());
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
  // SIGKILL: no handler, no destructor, no clean close of the database.
  void kill_server() {
    kill(pid_, SIGKILL);
    ASSERT_EQ(waitpid(pid_, nullptr, 0), pid_);
    pid_ = -1;
  }
  // A test that failed before stop() still ends its server.
  void TearDown() override {
    if (pid_ > 0 && waitpid(pid_, nullptr, WNOHANG) == 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  static std::string role(int port, const std::string& token) {
    WsClient ws(port);
    ws.send(json{{"op", "hello"}, {"token", token}}.dump());
    return json::parse(ws.read())["role"];
  }
  fs::path out() const { return dir_ / "serve.out"; }
  fs::path err() const { return dir_ / "serve.err"; }
  fs::path db() const { return dir_ / "episodes.db"; }
  pid_t pid_ = -1;
};

// An operator's connection to the server on `port` (token "tok").
std::unique_ptr<WsClient> operator_client(int port) {
  auto ws = std::make_unique<WsClient>(port);
  ws->send(json{{"op", "hello"}, {"token", "tok"}}.dump());
  ws->read();
  return ws;
}

// The next text message from `ws` for which `want` is true; the test fails (and it returns null)
// on an error message.
json until(WsClient& ws, const std::function<bool(const json&)>& want) {
  for (;;) {
    bool binary = false;
    const std::string m = ws.read(&binary);
    if (binary) continue;
    const json j = json::parse(m);
    EXPECT_NE(j["op"], "error") << m;
    if (j["op"] == "error") return nullptr;
    if (want(j)) return j;
  }
}

// The event of kind `kind` for any flight.
json until_event(WsClient& ws, const std::string& kind) {
  return until(ws, [&](const json& j) { return j["op"] == "event" && j["kind"] == kind; });
}

// The event that ends the next flight to end: "ended" or "error".
json until_end(WsClient& ws) {
  return until(ws, [&](const json& j) { return j["op"] == "event" && j["kind"] != "started"; });
}

// Reads until `flight` has flown `steps` control steps; the test fails if it ends first.
void until_step(WsClient& ws, const std::string& flight, int steps) {
  const json j = until(ws, [&](const json& m) {
    if (m.value("flight", "") != flight) return false;
    return (m["op"] == "event" && m["kind"] != "started") ||
           (m["op"] == "telemetry" && m["step"].get<int>() >= steps);
  });
  EXPECT_EQ(j.value("op", ""), "telemetry") << "the flight was too short: " << j.dump();
}

// SQLite's own check of the whole file: "ok" when every page and index is sound.
std::string integrity(const fs::path& db) {
  sqlite3* conn = nullptr;
  std::string result = "cannot open";
  if (sqlite3_open_v2(db.c_str(), &conn, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(conn, "PRAGMA integrity_check", -1, &s, nullptr) == SQLITE_OK &&
        sqlite3_step(s) == SQLITE_ROW)
      result = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
    sqlite3_finalize(s);
  }
  sqlite3_close(conn);
  return result;
}

json episodes(int port) { return json::parse(http_get(port, "/api/episodes").body()); }

TEST_F(ServeCli, StartsAnswersAndStopsOnCtrlC) {
  const int port = start("--token", "tok");
  ASSERT_GT(port, 0) << slurp(out());
  EXPECT_NE(slurp(out()).find("operator token: tok"), std::string::npos);
  const auto config = skytopia::server::testing::http_get(port, "/api/config");
  EXPECT_EQ(json::parse(config.body())["default_scene"], "indoor-01");
  EXPECT_EQ(role(port, "tok"), "operator");
  EXPECT_EQ(role(port, "to"), "viewer");
  EXPECT_EQ(stop(), 0);
  EXPECT_NE(slurp(out()).find("shutting down"), std::string::npos);
}

TEST_F(ServeCli, AnAllowedOriginMayConnectAndOthersStillMayNot) {
  const int port = start("--token", "tok", {}, {"--allow-origin", "https://app.foxglove.dev"});
  ASSERT_GT(port, 0) << slurp(out());
  WsClient foxglove(port, "https://app.foxglove.dev", "foxglove.sdk.v1");
  EXPECT_EQ(foxglove.subprotocol(), "foxglove.sdk.v1");
  EXPECT_EQ(json::parse(foxglove.read())["op"], "serverInfo");
  EXPECT_ANY_THROW(WsClient(port, "https://elsewhere.example", "foxglove.sdk.v1"));
  EXPECT_ANY_THROW(WsClient(port, "https://elsewhere.example"));
  EXPECT_EQ(stop(), 0);
  // The refused origin is told once, with the flag that would let it in.
  const std::string told = slurp(err());
  const std::string line =
      "refused a WebSocket from origin https://elsewhere.example (serve --allow-origin "
      "https://elsewhere.example lets its pages connect)";
  const size_t at = told.find(line);
  EXPECT_NE(at, std::string::npos) << told;
  EXPECT_EQ(told.find(line, at + 1), std::string::npos) << told;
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

// A start and a goal in the scene's largest connected region, as the protocol's points: its
// first cell and its last (row by row) for a flight long enough to be interrupted in the middle,
// or its first and the next cell 2 m from it for a short one.
std::array<json, 2> flight_ends(int port, bool long_flight) {
  const std::vector<Eigen::Vector2f> cells = skytopia::server::station::largest_region_cells(
      json::parse(http_get(port, "/api/scenes/indoor-01/map", "tok").body()));
  const auto at = [](const Eigen::Vector2f& c) { return json{c.x(), c.y(), 1.0}; };
  if (long_flight) return {at(cells.front()), at(cells.back())};
  for (const Eigen::Vector2f& c : cells)
    if ((c - cells.front()).norm() >= 2.0f) return {at(cells.front()), at(c)};
  return {at(cells.front()), at(cells.back())};
}

json fly(bool long_flight, int port, double speed = 1) {
  const auto [start_at, goal] = flight_ends(port, long_flight);
  return {
      {"op", "fly"}, {"agent", "expert"}, {"start", start_at}, {"goal", goal}, {"speed", speed}};
}

TEST_F(ServeCli, AKilledServerLeavesItsEpisodesReadableAndTheFlightIncomplete) {
  int port = start("--token", "tok");
  ASSERT_GT(port, 0) << slurp(out());
  {
    auto ws = operator_client(port);
    ws->send(fly(true, port).dump());
    // Killed two seconds in, past the recorder's first batches of 50 steps.
    until_step(*ws, until_event(*ws, "started")["flight"], 100);
    kill_server();
  }
  EXPECT_EQ(integrity(db()), "ok");
  // The next serve opens the same file, keeps the flight, and marks it incomplete.
  port = start("--token", "tok");
  ASSERT_GT(port, 0) << slurp(out());
  const json listed = episodes(port);
  ASSERT_EQ(listed.size(), 1u) << listed.dump();
  EXPECT_EQ(listed[0]["state"], "incomplete");
  EXPECT_GE(listed[0]["steps"].get<int>(), 50);  // at most the last batch is lost
  const int id = listed[0]["id"];
  const json detail = json::parse(http_get(port, "/api/episodes/" + std::to_string(id)).body());
  EXPECT_EQ(detail["steps"].size(), listed[0]["steps"].get<size_t>());
  EXPECT_EQ(stop(), 0);
}

TEST_F(ServeCli, AServerKilledDuringAComparisonKeepsItsRuns) {
  int port = start("--token", "tok");
  ASSERT_GT(port, 0) << slurp(out());
  std::string comparison;
  {
    auto ws = operator_client(port);
    json request = fly(true, port);
    request["op"] = "compare";
    request.erase("agent");
    request["agents"] = {"goal-follower", "expert"};  // the blind one ends first, in a collision
    ws->send(request.dump());
    const json runs = until(*ws, [](const json& j) { return j["op"] == "comparison"; });
    comparison = runs["comparison"];
    // Killed two seconds into the second run.
    until_step(*ws, runs["flights"][1]["flight"], 100);
    kill_server();
  }
  EXPECT_EQ(integrity(db()), "ok");
  port = start("--token", "tok");
  ASSERT_GT(port, 0) << slurp(out());
  const json detail = json::parse(http_get(port, "/api/comparisons/" + comparison).body());
  ASSERT_EQ(detail["runs"].size(), 2u) << detail.dump();
  EXPECT_EQ(detail["runs"][0]["agent"], "goal-follower");
  EXPECT_EQ(detail["runs"][0]["state"], "complete");
  EXPECT_EQ(detail["runs"][1]["agent"], "expert");
  EXPECT_EQ(detail["runs"][1]["state"], "incomplete");
  EXPECT_GE(episodes(port)[0]["steps"].get<int>(), 50);
  EXPECT_EQ(stop(), 0);
}

// A tmpfs of `bytes` mounted at `dir` while it lives: a disk that really fills (ENOSPC).
// Mounting needs root, as CI has; mounted() says whether it worked.
class SmallDisk {
 public:
  SmallDisk(const fs::path& dir, size_t bytes) : dir_(dir) {
    fs::create_directories(dir);
    const std::string options = "size=" + std::to_string(bytes);
    if (mount("skytopia-test", dir.c_str(), "tmpfs", 0, options.c_str()) == 0)
      mounted_ = true;
    else
      why_ = std::strerror(errno);
  }
  ~SmallDisk() {
    if (mounted_) umount2(dir_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& why() const { return why_; }
  // Writes `file` until the disk has no room left.
  void fill(const fs::path& file) const {
    std::FILE* f = std::fopen(file.c_str(), "wb");
    ASSERT_TRUE(f);
    const std::vector<char> block(4096, 'x');
    while (std::fwrite(block.data(), 1, block.size(), f) == block.size() && std::fflush(f) == 0) {
    }
    std::fclose(f);
  }

 private:
  fs::path dir_;
  bool mounted_ = false;
  std::string why_;
};

TEST_F(ServeCli, AFullDiskEndsTheFlightWithAnErrorAndKeepsWhatWasRecorded) {
  const fs::path disk = dir_ / "disk", file = disk / "episodes.db", filler = disk / "filler";
  SmallDisk small(disk, 16u << 20);
  if (!small.mounted()) GTEST_SKIP() << "cannot mount a tmpfs at " << disk << ": " << small.why();
  const int port = start("--token", "tok", file);
  ASSERT_GT(port, 0) << slurp(out());
  auto ws = operator_client(port);
  ws->send(fly(false, port, 4).dump());
  ASSERT_EQ(until_end(*ws)["detail"].value("termination", ""), "success");
  const json first = episodes(port);
  ASSERT_EQ(first.size(), 1u);
  const std::string first_steps = http_get(port, "/api/episodes/1").body();
  const auto expect_failed = [&](const std::string& why) {
    const json end = until_end(*ws);
    EXPECT_EQ(end["kind"], "error") << end.dump();
    const std::string message = end["detail"].value("message", "");
    EXPECT_NE(message.find("recording failed, so the flight was " + why), std::string::npos)
        << message;
    EXPECT_NE(message.find("database or disk is full"), std::string::npos) << message;
  };

  // The disk fills while a flight records: it stops with the store's reason.
  ws->send(fly(true, port).dump());
  until_step(*ws, until_event(*ws, "started")["flight"], 100);
  small.fill(filler);
  expect_failed("stopped");
  // A flight asked for while there is no room is not flown; the station carries on.
  ws->send(fly(false, port, 4).dump());
  expect_failed("not flown");
  EXPECT_NE(slurp(err()).find("full"), std::string::npos) << slurp(err());
  EXPECT_EQ(episodes(port).back(), first[0]);  // the first flight is as it was
  EXPECT_EQ(http_get(port, "/api/episodes/1").body(), first_steps);

  // Room again: the next flight is recorded whole, and the stopped one's end is written.
  fs::remove(filler);
  ws->send(fly(false, port, 4).dump());
  ASSERT_EQ(until_end(*ws)["detail"].value("termination", ""), "success");
  const json after = episodes(port);
  ASSERT_EQ(after.size(), 3u) << after.dump();
  EXPECT_EQ(after[0]["termination"], "success");
  EXPECT_EQ(after[1]["state"], "complete");
  EXPECT_EQ(after[1]["termination"], "error");
  EXPECT_GE(after[1]["steps"].get<int>(), 50);
  EXPECT_EQ(after[2], first[0]);
  EXPECT_EQ(stop(), 0);
  EXPECT_EQ(integrity(file), "ok");
}

TEST_F(ServeCli, RefusesADatabaseItCannotReadOrFromALaterVersionAndLeavesItAsItWas) {
  const fs::path db = dir_ / "not-a-database.db";
  const std::string garbage(4096, '\x5a');
  std::ofstream(db, std::ios::binary) << garbage;
  expect_bad_input("serve --port 0 --db '" + db.string() + "'", db.string());
  EXPECT_EQ(slurp(db), garbage);

  // One that a later version wrote: its schema version is past ours.
  ASSERT_GT(start("--token", "tok"), 0) << slurp(out());
  ASSERT_EQ(stop(), 0);
  sqlite3* conn = nullptr;
  ASSERT_EQ(sqlite3_open(this->db().c_str(), &conn), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(conn, "PRAGMA user_version = 99", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(conn);
  const std::string future = slurp(this->db());
  expect_bad_input("serve --port 0 --db '" + this->db().string() + "'", this->db().string());
  EXPECT_EQ(slurp(this->db()), future);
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
