// The ground station through its real HTTP/WebSocket edge: roles, a flight streamed to its end and
// recorded, stopping a flight, and bad messages that get errors while the station carries on.
#include "server/ground_station.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/nav/episode_sampler.h"
#include "engine/scene/scene_folder.h"
#include "server/scene_args.h"
#include "tests/server/ws_test_client.h"

namespace skytopia::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::WsClient;

constexpr const char* kToken = "secret-token";

class Station : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path cache = fs::path(::testing::TempDir()) / "ground_station_cache";
    setenv("SKYTOPIA_CACHE_DIR", cache.c_str(), 1);
    // A free start and a reachable goal of the default scene, from the episode sampler.
    const scene::Scene s =
        scene::load_scene(scene_dir("indoor-01"), scene::kSpecOnly | scene::kSdf);
    nav::SamplerOptions o;
    o.count = 1;
    o.seed = 5;
    episode_ = new eval::Episode(nav::sample_episodes(s, o).episodes[0]);
    bounds_ = s.spec.bounds;
  }
  static void TearDownTestSuite() { delete episode_; }

  void SetUp() override {
    db_ = fs::path(::testing::TempDir()) /
          (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".db");
    fs::remove(db_);
    store_ = std::make_unique<EpisodeStore>(db_.string());
    StationOptions so;
    so.token = kToken;
    so.renderer = "cpu";
    so.render_threads = 2;
    station_ = std::make_unique<GroundStation>(so, store_.get());
    ServerOptions ho;
    ho.port = 0;
    http_ = std::make_unique<HttpServer>(ho, station_.get());
    http_->start();
  }
  void TearDown() override {
    http_->stop();
    station_.reset();
    store_.reset();
  }

  std::unique_ptr<WsClient> client(bool operator_role) {
    auto c = std::make_unique<WsClient>(http_->port());
    c->send(operator_role ? json({{"op", "hello"}, {"token", kToken}}).dump()
                          : json({{"op", "hello"}}).dump());
    const json welcome = json::parse(c->read());
    EXPECT_EQ(welcome["op"], "welcome");
    EXPECT_EQ(welcome["role"], operator_role ? "operator" : "viewer");
    return c;
  }
  // Reads until a text message with op `op` (skipping telemetry and frames).
  json until(WsClient& c, const std::string& op, const std::string& kind = "") {
    for (;;) {
      bool binary = false;
      const std::string m = c.read(&binary);
      if (binary) continue;
      const json j = json::parse(m);
      if (j["op"] == op && (kind.empty() || j.value("kind", "") == kind)) return j;
    }
  }
  json fly_request(double speed) {
    const eval::Episode& e = *episode_;
    return {{"op", "fly"},
            {"scene", "indoor-01"},
            {"agent", "expert"},
            {"mode", "point"},
            {"start", {e.start_position.x(), e.start_position.y(), e.start_position.z()}},
            {"goal", {e.goal_position.x(), e.goal_position.y(), e.goal_position.z()}},
            {"speed", speed}};
  }

  static eval::Episode* episode_;
  static scene::Aabb bounds_;
  fs::path db_;
  std::unique_ptr<EpisodeStore> store_;
  std::unique_ptr<GroundStation> station_;
  std::unique_ptr<HttpServer> http_;
};
eval::Episode* Station::episode_ = nullptr;
scene::Aabb Station::bounds_;

TEST_F(Station, ViewersWatchButCannotControl) {
  auto viewer = client(false);
  viewer->send(fly_request(0).dump());
  const json refused = json::parse(viewer->read());
  EXPECT_EQ(refused["op"], "error");
  EXPECT_NE(refused["message"].get<std::string>().find("operator token"), std::string::npos);
  auto wrong = std::make_unique<WsClient>(http_->port());
  wrong->send(R"({"op":"hello","token":"guess"})");
  EXPECT_EQ(json::parse(wrong->read())["role"], "viewer");
}

TEST_F(Station, AFlightStreamsToItsEndAndIsRecorded) {
  auto op = client(true);
  auto viewer = client(false);
  op->send(fly_request(0).dump());
  const json started = until(*op, "flight");
  const std::string flight = started["flight"];
  // The viewer sees the same flight: its path, frames, telemetry and the end.
  int frames = 0, telemetry = 0;
  bool path = false;
  json ended;
  for (;;) {
    bool binary = false;
    const std::string m = viewer->read(&binary);
    if (binary) {
      ASSERT_GE(m.size(), 14u);
      EXPECT_EQ(m.substr(0, 4), "SKYF");
      EXPECT_EQ(static_cast<unsigned char>(m[12]), 0xFF);  // a JPEG follows the header
      EXPECT_EQ(static_cast<unsigned char>(m[13]), 0xD8);
      ++frames;
      continue;
    }
    const json j = json::parse(m);
    if (j["op"] == "telemetry") ++telemetry;
    if (j["op"] == "path") path = j["points"].size() >= 2;
    if (j["op"] == "event" && j["kind"] == "ended") {
      ended = j;
      break;
    }
  }
  EXPECT_TRUE(path);
  EXPECT_GT(frames, 0);
  EXPECT_GT(telemetry, 0);
  EXPECT_EQ(ended["flight"], flight);
  EXPECT_EQ(ended["detail"]["termination"], "success");
  const int steps = ended["detail"]["steps"];

  station_->wait_idle();
  const std::vector<EpisodeRow> rows = store_->list();
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].state, "complete");
  EXPECT_EQ(rows[0].termination, "success");
  EXPECT_EQ(rows[0].steps, steps);             // every 50 Hz step, none dropped
  EXPECT_EQ(rows[0].frames, (steps + 1) / 2);  // a frame every 2nd step
  const std::vector<StepRow> stored = store_->steps(rows[0].id);
  ASSERT_EQ(static_cast<int>(stored.size()), steps);
  EXPECT_EQ(stored.front().step, 1);
  EXPECT_LT(std::abs(stored.back().goal_distance), 0.5f);

  // The REST API serves the recording.
  const json list = json::parse(testing::http_get(http_->port(), "/api/episodes").body());
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0]["agent"], "expert");
  const auto frame =
      testing::http_get(http_->port(), "/api/episodes/" + std::to_string(rows[0].id) + "/frames/0");
  EXPECT_EQ(frame.result_int(), 200);
  EXPECT_EQ(frame[testing::http::field::content_type], "image/jpeg");
  EXPECT_EQ(testing::http_get(http_->port(), "/api/episodes/999").result_int(), 404);
  EXPECT_EQ(json::parse(testing::http_get(http_->port(), "/api/scenes").body()).size(), 94u);
}

TEST_F(Station, TheOperatorCanStopAFlight) {
  auto op = client(true);
  op->send(fly_request(1.0).dump());  // real time: long enough to stop
  const std::string flight = until(*op, "flight")["flight"];
  op->send(json({{"op", "stop"}, {"flight", flight}}).dump());
  const json ended = until(*op, "event", "ended");
  EXPECT_EQ(ended["detail"]["termination"], "stopped");
  station_->wait_idle();
  EXPECT_EQ(store_->list()[0].termination, "stopped");
}

TEST_F(Station, BadMessagesGetAnErrorAndTheStationCarriesOn) {
  auto op = client(true);
  auto other = client(false);
  json far = fly_request(0);
  far["goal"] = {bounds_.max.x() + 100, 1, 1};
  json unknown_scene = fly_request(0);
  unknown_scene["scene"] = "atlantis-01";
  json unknown_agent = fly_request(0);
  unknown_agent["agent"] = "pilot";
  json bad_goal = fly_request(0);
  bad_goal["goal"] = {1, "x", 1};
  json bad_speed = fly_request(0);
  bad_speed["speed"] = 1000;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{not json", "not a JSON object"},
      {R"({"op":"teleport"})", "unknown op"},
      {R"({"goal":[1,2,3]})", "'op'"},
      {R"({"op":"fly","goal":[NaN,1,1]})", "not a JSON object"},
      {far.dump(), "outside the scene bounds"},
      {unknown_scene.dump(), "unknown scene"},
      {unknown_agent.dump(), "unknown agent"},
      {bad_goal.dump(), "goal"},
      {bad_speed.dump(), "speed"},
      {R"({"op":"stop","flight":"f99"})", "no running flight"},
      {std::string(1100000, ' '), "over the"},
  };
  for (const auto& [message, expected] : cases) {
    op->send(message);
    const json reply = json::parse(op->read());
    EXPECT_EQ(reply["op"], "error") << message.substr(0, 60);
    EXPECT_NE(reply["message"].get<std::string>().find(expected), std::string::npos)
        << message.substr(0, 60) << " -> " << reply.dump();
  }
  op->send_binary("\x01\x02");
  EXPECT_NE(json::parse(op->read())["message"].get<std::string>().find("binary"),
            std::string::npos);
  // Both clients still work, and the other one saw none of those errors.
  op->send(R"({"op":"ping"})");
  EXPECT_EQ(json::parse(op->read())["op"], "pong");
  other->send(R"({"op":"ping"})");
  EXPECT_EQ(json::parse(other->read())["op"], "pong");
  EXPECT_TRUE(store_->list().empty());
}

}  // namespace
}  // namespace skytopia::server
