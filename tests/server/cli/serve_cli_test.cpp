// `skytopia serve` as a user starts it: it prints its URL and token, answers on that port, and
// Ctrl-C stops it cleanly; a token can come from a file, and is then never printed; bad flags exit
// 2 naming them.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <thread>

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
    EXPECT_TRUE(WIFEXITED(status)) << status;
    return WEXITSTATUS(status);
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
