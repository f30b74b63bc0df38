// `skytopia serve` as a user starts it: it prints its URL and token, answers on that port, and
// Ctrl-C stops it cleanly; bad flags exit 2 naming them.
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

class ServeCli : public skytopia::testing::CliTest {};

TEST_F(ServeCli, StartsAnswersAndStopsOnCtrlC) {
  const fs::path out = dir_ / "serve.out";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cache = (dir_ / "cache").string();
    setenv("SKYTOPIA_CACHE_DIR", cache.c_str(), 1);
    if (!freopen(out.c_str(), "w", stdout)) _exit(3);
    const std::string db = (dir_ / "episodes.db").string();
    execl(SKYTOPIA_BIN, SKYTOPIA_BIN, "serve", "--port", "0", "--db", db.c_str(), "--token", "tok",
          nullptr);
    _exit(4);
  }
  // Wait for the URL line.
  int port = 0;
  for (int i = 0; i < 600 && port == 0; ++i) {
    std::smatch m;
    const std::string text = slurp(out);
    if (std::regex_search(text, m, std::regex("http://127\\.0\\.0\\.1:([0-9]+)")))
      port = std::stoi(m[1]);
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_GT(port, 0) << slurp(out);
  EXPECT_NE(slurp(out).find("operator token: tok"), std::string::npos);
  const auto config = skytopia::server::testing::http_get(port, "/api/config");
  EXPECT_EQ(nlohmann::json::parse(config.body())["default_scene"], "indoor-01");
  skytopia::server::testing::WsClient ws(port);
  ws.send(R"({"op":"hello","token":"tok"})");
  EXPECT_EQ(nlohmann::json::parse(ws.read())["role"], "operator");

  kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_NE(slurp(out).find("shutting down"), std::string::npos);
}

TEST_F(ServeCli, BadFlagsExitTwoNamingThem) {
  expect_bad_input("serve --port 70000", "--port");
  expect_bad_input("serve --scene atlantis-01", "--scene");
  expect_bad_input("serve --agent pilot", "--agent");
  expect_bad_input("serve --host not-an-address --port 0 --db '" + (dir_ / "e.db").string() + "'",
                   "--host");
}

}  // namespace
