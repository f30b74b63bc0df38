// The ground station as a hostile client meets it, through the real HTTP edge: request paths that
// try to leave the web root, and what a viewer (no operator token) may make the server do. The
// reliability campaign grows this suite; every case tried is listed here.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "server/station/ground_station.h"
#include "tests/server/station/builtin_roster.h"
#include "tests/server/station/live_station.h"
#include "tests/server/station/sample_episode.h"
#include "tests/server/station/ws_test_client.h"

namespace skytopia::server::station {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::http_get;
using testing::http_raw;

constexpr const char* kToken = "hostile-suite-token";
constexpr int kViewBurst = 4;

class Hostile : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path base = fs::path(::testing::TempDir()) / "hostile";
    fs::remove_all(base);
    cache_ = base / "cache";
    setenv("SKYTOPIA_CACHE_DIR", cache_.c_str(), 1);
    const fs::path web = base / "web";
    fs::create_directories(web / "assets");
    std::ofstream(web / "index.html") << "<html>station</html>";
    std::ofstream(web / "assets" / "app.js") << "app";
    std::ofstream(base / "secret.txt") << "secret outside the root";
    fs::create_symlink(base / "secret.txt", web / "leak.txt");
    db_ = base / "episodes.db";
    // Goal views refill so slowly that the test's own pace cannot matter.
    StationOptions so;
    so.agents = testing::builtin_roster();
    so.token = kToken;
    so.renderer = "cpu";
    so.render_threads = 1;
    so.view_burst = kViewBurst;
    so.views_per_second = 0.001;
    ServerOptions ho;
    ho.static_dir = web.string();
    live_ = std::make_unique<testing::LiveStation>(db_, so, ho);
  }
  void TearDown() override { live_.reset(); }
  int port() const { return live_->http->port(); }
  int status(const std::string& target, const std::string& token = "") {
    return http_get(port(), target, token).status;
  }

  fs::path cache_, db_;
  std::unique_ptr<testing::LiveStation> live_;
};

TEST_F(Hostile, FilesComeOnlyFromUnderTheWebRoot) {
  EXPECT_EQ(http_get(port(), "/").body(), "<html>station</html>");
  EXPECT_EQ(http_get(port(), "/assets/app.js").body(), "app");
  const std::string passwd = "/etc/passwd";
  for (const std::string& target :
       {"/" + passwd, "//" + passwd, "/" + db_.string(), std::string("/../"),
        std::string("/../../../../etc/passwd"), std::string("/assets/../../secret.txt"),
        std::string("/%2e%2e/%2e%2e/%2e%2e/etc/passwd"), std::string("/%2E%2E/secret.txt"),
        std::string("/..%2f..%2f..%2fetc%2fpasswd"), std::string("/%2f%2fetc%2fpasswd"),
        std::string("/%2fetc/passwd"), std::string("/..%5c..%5csecret.txt"),
        std::string("/%252e%252e/%252e%252e/etc/passwd"), std::string("/leak.txt"),
        std::string("/index.html%00.js"), std::string("/%zz"), "/" + std::string(4000, 'a')}) {
    const testing::HttpReply reply = http_get(port(), target);
    EXPECT_EQ(reply.status, 404) << target.substr(0, 80);
    EXPECT_EQ(reply.body().find("root:"), std::string::npos) << target.substr(0, 80);
    EXPECT_EQ(reply.body().find("secret"), std::string::npos) << target.substr(0, 80);
  }
  // Raw requests, byte for byte: backslashes and an absolute-form target.
  for (const std::string target : {"/..\\..\\secret.txt", "/assets\\..\\..\\secret.txt",
                                   "http://127.0.0.1/../../etc/passwd"}) {
    const testing::HttpReply reply =
        http_raw(port(), "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
    EXPECT_TRUE(reply.status == 404 || reply.status == 400) << target << ": " << reply.status;
    EXPECT_EQ(reply.body().find("secret"), std::string::npos) << target;
  }
  // A target past the parser's header limit gets no file, and the server carries on.
  EXPECT_NE(http_raw(port(), "GET /" + std::string(20000, 'a') + " HTTP/1.1\r\n\r\n").status, 200);
  EXPECT_EQ(status("/assets/app.js"), 200);
}

TEST_F(Hostile, ViewersCannotGenerateScenesAndGoalViewsAreLimited) {
  // A scene that is not in the cache: a viewer (or a wrong token) gets 403 and nothing is made.
  for (const char* part : {"map", "map.jpg", "points", "view?x=1&y=1&yaw=0"}) {
    const std::string target = std::string("/api/scenes/indoor-01/") + part;
    const testing::HttpReply reply = http_get(port(), target);
    EXPECT_EQ(reply.status, 403) << part;
    EXPECT_NE(json::parse(reply.body())["message"].get<std::string>().find("operator"),
              std::string::npos);
    EXPECT_EQ(status(target, "a-guess"), 403) << part;
  }
  EXPECT_FALSE(fs::exists(cache_ / "indoor-01"));
  // The operator may: the scene is generated, and from then on viewers see it too.
  EXPECT_EQ(status("/api/scenes/indoor-01/map", kToken), 200);
  EXPECT_TRUE(fs::exists(cache_ / "indoor-01" / "scene.json"));
  EXPECT_EQ(status("/api/scenes/indoor-01/map"), 200);

  // Goal views: viewers share one allowance, however many connections they open.
  const eval::Episode e = skytopia::testing::sample_episode("indoor-01", 3);
  const std::string view = "/api/scenes/indoor-01/view?x=" + std::to_string(e.start_position.x()) +
                           "&y=" + std::to_string(e.start_position.y()) + "&yaw=0";
  for (int i = 0; i < 2 * kViewBurst; ++i) {
    const testing::HttpReply reply = http_get(port(), view);  // a new connection each time
    EXPECT_EQ(reply.status, i < kViewBurst ? 200 : 429) << i;
    if (i < kViewBurst) {
      EXPECT_EQ(reply.content_type, "image/jpeg");
    }
  }
  // An operator's connection has its own allowance, which the viewers did not use up, and which
  // is limited too.
  const std::vector<testing::HttpReply> op =
      testing::http_get_all(port(), std::vector<std::string>(2 * kViewBurst, view), kToken);
  for (int i = 0; i < 2 * kViewBurst; ++i) EXPECT_EQ(op[i].status, i < kViewBurst ? 200 : 429);
  // The station carries on serving everything else.
  EXPECT_EQ(status("/api/config"), 200);
}

TEST_F(Hostile, EveryApiRouteRefusesBadParametersWithAMessage) {
  ASSERT_EQ(status("/api/scenes/indoor-01/map", kToken), 200);  // generated: its routes answer
  const std::string s = "/api/scenes/indoor-01/";
  const std::vector<std::pair<std::string, int>> cases = {
      {s + "points?max=0", 400},
      {s + "points?max=-5", 400},
      {s + "points?max=200001", 400},
      {s + "points?max=abc", 400},
      {s + "points?max=", 400},
      {s + "points?max=1e400", 400},
      {s + "points?max=nan", 400},
      {s + "points?max=1;2", 400},
      {s + "view", 400},
      {s + "view?x=1&y=1", 400},
      {s + "view?x=a&y=1&yaw=0", 400},
      {s + "view?x=1e999&y=1&yaw=0", 400},
      {s + "view?x=1e6&y=1&yaw=0", 400},
      {s + "view?x=1&y=1&yaw=inf", 400},
      {s + "view?x=1&y=-1e6&yaw=0", 400},
      {s + "line", 400},
      {s + "line?x0=1&y0=1&x1=2", 400},
      {s + "line?x0=1&y0=1&x1=2&y1=z", 400},
      {s + "line?x0=-1e9&y0=0&x1=0&y1=0", 400},
      {s + "bogus", 404},
      {s, 404},
      {"/api/scenes/indoor-01", 404},
      {"/api/scenes/nope/map", 404},
      {"/api/scenes/../../etc/passwd/map", 404},
      {"/api/scenes//map", 404},
      {"/api/episodes/abc", 400},
      {"/api/episodes/1x", 400},
      {"/api/episodes/", 400},
      {"/api/episodes/-1", 404},
      {"/api/episodes/99999999999999999999", 404},
      {"/api/episodes/1/frames/0", 404},
      {"/api/comparisons/nope", 404},
      {"/api/comparisons/%27%3B%20DROP%20TABLE%20episodes", 404},
      {"/api/nothing", 404},
      {"/api/", 404},
  };
  for (const auto& [target, expected] : cases) {
    const testing::HttpReply reply = http_get(port(), target, kToken);
    EXPECT_EQ(reply.status, expected) << target;
    ASSERT_TRUE(json::accept(reply.body())) << target << ": " << reply.body();
    EXPECT_FALSE(json::parse(reply.body()).value("message", "").empty()) << target;
  }
  // Filters are values, never SQL: an injection attempt finds nothing and breaks nothing.
  for (const char* filter :
       {"scene=%27%20OR%201%3D1%20--", "agent=x%27%3B%20DROP%20TABLE%20episodes", "mode=%00",
        "termination=%5C", "comparison=%"}) {
    const testing::HttpReply reply = http_get(port(), std::string("/api/episodes?") + filter);
    EXPECT_EQ(reply.status, 200) << filter;
    EXPECT_EQ(reply.body(), "[]") << filter;
  }
  EXPECT_EQ(status("/api/episodes"), 200);
  EXPECT_EQ(status("/api/config"), 200);
}

}  // namespace
}  // namespace skytopia::server::station
