// The ground station through its real HTTP/WebSocket edge: roles, a flight streamed to its end and
// recorded, stopping a flight, comparisons, the scene views the browser draws, the ops that
// protocol.json lists, that every JSON object sent has exactly the keys protocol.json's "fields"
// give it, and bad messages that get errors while the station carries on.
#include "server/station/ground_station.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "engine/scene/scene_folder.h"
#include "server/mcap/episode_mcap.h"
#include "server/station/frame_message.h"
#include "server/station/protocol_constants.h"
#include "tests/server/mcap/mcap_check.h"
#include "tests/server/mcap/sample_recording.h"
#include "tests/server/station/builtin_roster.h"
#include "tests/server/station/live_station.h"
#include "tests/server/station/sample_episode.h"
#include "tests/server/station/ws_test_client.h"

namespace skytopia::server::station {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::WsClient;

constexpr const char* kToken = "secret-token";

const json& protocol_json() {
  static const json j = [] {
    std::ifstream in(SKYTOPIA_PROTOCOL_JSON);
    return json::parse(in);
  }();
  return j;
}

// `j` has exactly the keys protocol.json's fields[kind] lists (those ending in '?' may be absent).
void expect_fields(const json& j, const std::string& kind) {
  const json& fields = protocol_json()["fields"];
  ASSERT_TRUE(fields.contains(kind)) << "protocol.json has no fields for '" << kind << "'";
  ASSERT_TRUE(j.is_object()) << kind << ": " << j.dump();
  std::set<std::string> allowed;
  for (std::string key : fields[kind]) {
    const bool optional = key.back() == '?';
    if (optional) key.pop_back();
    if (!optional) {
      EXPECT_TRUE(j.contains(key)) << kind << " lacks '" << key << "'";
    }
    allowed.insert(key);
  }
  for (const auto& [key, value] : j.items())
    EXPECT_TRUE(allowed.count(key)) << kind << " sends '" << key << "', which protocol.json lacks";
}

// A result (eval's, with the station's record id), with its metrics.
void expect_result_fields(const json& j) {
  expect_fields(j, "result");
  expect_fields(j["metrics"], "metrics");
}

// A WebSocket text message by its op, with what it carries: an event's detail by its kind (an
// ended flight's is its result), and a comparison's flights.
void expect_message_fields(const json& j) {
  const std::string op = j.value("op", "");
  expect_fields(j, op);
  if (op == "event") {
    const std::string kind = j.value("kind", "");
    if (kind == "ended")
      expect_result_fields(j["detail"]);
    else
      expect_fields(j["detail"], kind + "_detail");
  }
  if (op == "comparison")
    for (const json& f : j["flights"]) expect_fields(f, "comparison_flight");
}

class Station : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path cache = fs::path(::testing::TempDir()) / "ground_station_cache";
    setenv("SKYTOPIA_CACHE_DIR", cache.c_str(), 1);
    episode_ = new eval::Episode(skytopia::testing::sample_episode("indoor-01", 5, &bounds_));
  }
  static void TearDownTestSuite() { delete episode_; }

  void SetUp() override {
    db_ = fs::path(::testing::TempDir()) /
          (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".db");
    fs::remove(db_);
    StationOptions so;
    so.agents = testing::builtin_roster();
    so.token = kToken;
    so.renderer = "cpu";
    so.render_threads = 2;
    so.episode_mcap = [](const EpisodeStore& store, int64_t id) {
      return mcap::recording_bytes(store, mcap::episode_recording(store, id));
    };
    live_ = std::make_unique<testing::LiveStation>(db_, so);
  }
  void TearDown() override { live_.reset(); }

  std::unique_ptr<WsClient> client(bool operator_role) {
    auto c = std::make_unique<WsClient>(http().port());
    c->send(operator_role ? json({{"op", "hello"}, {"token", kToken}}).dump()
                          : json({{"op", "hello"}}).dump());
    const json welcome = json::parse(c->read());
    expect_message_fields(welcome);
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
  EpisodeStore& store() { return *live_->store; }
  GroundStation& station() { return *live_->station; }
  HttpServer& http() { return *live_->http; }

  fs::path db_;
  std::unique_ptr<testing::LiveStation> live_;
};
eval::Episode* Station::episode_ = nullptr;
scene::Aabb Station::bounds_;

TEST_F(Station, ViewersWatchButCannotControl) {
  auto viewer = client(false);
  viewer->send(fly_request(0).dump());
  const json refused = json::parse(viewer->read());
  EXPECT_EQ(refused["op"], "error");
  EXPECT_NE(refused["message"].get<std::string>().find("operator token"), std::string::npos);
  auto wrong = std::make_unique<WsClient>(http().port());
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
      const std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(m.data()), m.size());
      const std::optional<FrameHeader> h = decode_frame_header(bytes);
      ASSERT_TRUE(h);
      EXPECT_EQ("f" + std::to_string(h->flight), flight);
      EXPECT_EQ(h->step % 2, 0u);
      EXPECT_GT(h->render_time_us, 1'600'000'000'000'000u);  // a wall-clock time (after 2020)
      ASSERT_GE(m.size(), protocol::kFrameHeaderBytes + 2);
      EXPECT_EQ(bytes[protocol::kFrameHeaderBytes], 0xFF);  // a JPEG follows the header
      EXPECT_EQ(bytes[protocol::kFrameHeaderBytes + 1], 0xD8);
      ++frames;
      continue;
    }
    const json j = json::parse(m);
    expect_message_fields(j);
    if (j["op"] == "telemetry") {
      ++telemetry;
      EXPECT_EQ(j["vb"].size(), 2u);
    }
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
  // The end arrives once the episode is stored: the browser can open it at once.
  const json stored_now = json::parse(
      testing::http_get(http().port(),
                        "/api/episodes/" + std::to_string(ended["detail"]["record"].get<int>()))
          .body());
  expect_fields(stored_now, "episode_detail");
  expect_result_fields(stored_now["result"]);
  EXPECT_EQ(stored_now["state"], "complete");
  EXPECT_EQ(stored_now["steps"].size(), static_cast<size_t>(steps));
  EXPECT_EQ(stored_now["steps"][0].size(), protocol_json()["step_row"].size());

  station().wait_idle();
  const std::vector<EpisodeRow> rows = store().list();
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].state, "complete");
  EXPECT_EQ(rows[0].termination, "success");
  EXPECT_EQ(rows[0].steps, steps);             // every 50 Hz step, none dropped
  EXPECT_EQ(rows[0].frames, (steps + 1) / 2);  // a frame every 2nd step
  const std::vector<StepRow> stored = store().steps(rows[0].id);
  ASSERT_EQ(static_cast<int>(stored.size()), steps);
  EXPECT_EQ(stored.front().step, 1);
  EXPECT_LT(std::abs(stored.back().goal_distance), 0.5f);

  // The REST API serves the recording.
  const json list = json::parse(testing::http_get(http().port(), "/api/episodes").body());
  ASSERT_EQ(list.size(), 1u);
  expect_fields(list[0], "episode_summary");
  EXPECT_EQ(list[0]["agent"], "expert");
  const auto frame =
      testing::http_get(http().port(), "/api/episodes/" + std::to_string(rows[0].id) + "/frames/0");
  EXPECT_EQ(frame.result_int(), 200);
  EXPECT_EQ(frame.content_type, "image/jpeg");
  EXPECT_EQ(testing::http_get(http().port(), "/api/episodes/999").result_int(), 404);
  const json scenes = json::parse(testing::http_get(http().port(), "/api/scenes").body());
  EXPECT_EQ(scenes.size(), 94u);
  for (const json& e : scenes) expect_fields(e, "scene_entry");
  expect_fields(json::parse(testing::http_get(http().port(), "/api/config").body()), "config");
}

TEST_F(Station, ARecordedEpisodeDownloadsAsMcap) {
  const int64_t id = skytopia::testing::record_sample_run(&store(), {.steps = 30});
  const std::string target = "/api/episodes/" + std::to_string(id) + "/mcap";
  const auto reply = testing::http_get(http().port(), target);
  ASSERT_EQ(reply.result_int(), 200) << reply.body();
  EXPECT_EQ(reply.content_type, "application/octet-stream");
  std::vector<std::string> problems;
  const skytopia::testing::McapContents c = skytopia::testing::read_mcap(reply.body(), &problems);
  for (const std::string& p : problems) ADD_FAILURE() << p;
  std::map<std::string, size_t> counts;
  for (const auto& m : c.messages) ++counts[c.channels.at(m.channel).topic];
  EXPECT_EQ(counts["/pose"], 30u);
  EXPECT_EQ(counts["/camera"], 15u);
  // Viewers and operators alike get it, as every episode route answers both.
  EXPECT_EQ(testing::http_get(http().port(), target, kToken).body(), reply.body());
  EXPECT_EQ(testing::http_get(http().port(), "/api/episodes/999/mcap").result_int(), 404);
  EXPECT_EQ(testing::http_get(http().port(), target + "/more").result_int(), 404);

  // A station that was handed no export has no such route.
  StationOptions plain;
  plain.agents = testing::builtin_roster();
  GroundStation bare(plain, &store());
  HttpRequest get;
  get.method = "GET";
  get.target = target;
  EXPECT_EQ(bare.http(get).status, 404);
}

TEST_F(Station, ServesTheViewsTheBrowserDraws) {
  const int port = http().port();
  const json map = json::parse(testing::http_get(port, "/api/scenes/indoor-01/map").body());
  const json& grid = map["grid"];
  const std::vector<int> region = grid["region"];
  EXPECT_EQ(region.size(), grid["nx"].get<size_t>() * grid["ny"].get<size_t>());
  // The episode's start is free on the grid the browser checks goals against.
  const Eigen::Vector3f& start = episode_->start_position;
  const int i = static_cast<int>(
      std::lround((start.x() - grid["origin"][0].get<float>()) / grid["cell"].get<float>()));
  const int j = static_cast<int>(
      std::lround((start.y() - grid["origin"][1].get<float>()) / grid["cell"].get<float>()));
  // Start and goal share a region, and blocked cells exist.
  const Eigen::Vector3f& goal = episode_->goal_position;
  const int gi = static_cast<int>(
      std::lround((goal.x() - grid["origin"][0].get<float>()) / grid["cell"].get<float>()));
  const int gj = static_cast<int>(
      std::lround((goal.y() - grid["origin"][1].get<float>()) / grid["cell"].get<float>()));
  const int nx = grid["nx"];
  EXPECT_GE(region[j * nx + i], 0);
  EXPECT_EQ(region[j * nx + i], region[gj * nx + gi]);
  EXPECT_NE(std::find(region.begin(), region.end(), -1), region.end());
  const auto image = testing::http_get(port, map["image"]["url"]);
  EXPECT_EQ(image.result_int(), 200);
  EXPECT_EQ(image.content_type, "image/jpeg");
  EXPECT_GT(map["image"]["width"].get<int>(), 100);

  const auto points = testing::http_get(port, "/api/scenes/indoor-01/points?max=1000");
  EXPECT_EQ(points.result_int(), 200);
  EXPECT_EQ(points.body().size() % 24, 0u);
  EXPECT_GT(points.body().size(), 24u * 500);
  EXPECT_LE(points.body().size(), 24u * 1000);
  const auto view =
      testing::http_get(port, "/api/scenes/indoor-01/view?x=" + std::to_string(start.x()) +
                                  "&y=" + std::to_string(start.y()) + "&yaw=0.5");
  EXPECT_EQ(view.result_int(), 200);
  EXPECT_EQ(view.content_type, "image/jpeg");

  // The straight line from start to goal: blocked exactly when the episode says so.
  const std::string line = "/api/scenes/indoor-01/line?x0=" + std::to_string(start.x()) +
                           "&y0=" + std::to_string(start.y()) + "&x1=" + std::to_string(goal.x()) +
                           "&y1=" + std::to_string(goal.y());
  const json check = json::parse(testing::http_get(port, line).body());
  expect_fields(check, "line_check");
  ASSERT_TRUE(episode_->difficulty);
  EXPECT_EQ(check["blocked"].get<bool>(), episode_->difficulty->line_blocked);
  EXPECT_NEAR(check["length"].get<double>(), episode_->euclidean_distance, 0.01);
  EXPECT_EQ(testing::http_get(port, "/api/scenes/indoor-01/line?x0=1&y0=1&x1=2").result_int(), 400);
  EXPECT_EQ(
      testing::http_get(port, "/api/scenes/indoor-01/line?x0=1&y0=1&x1=1e30&y1=2").result_int(),
      400);

  EXPECT_EQ(testing::http_get(port, "/api/scenes/atlantis-01/map").result_int(), 404);
  EXPECT_EQ(testing::http_get(port, "/api/scenes/indoor-01/sky").result_int(), 404);
  EXPECT_EQ(testing::http_get(port, "/api/scenes/indoor-01/view?x=1&y=nan&yaw=0").result_int(),
            400);
  EXPECT_EQ(testing::http_get(port, "/api/scenes/indoor-01/view?x=-50&y=1&yaw=0").result_int(),
            400);
  EXPECT_EQ(testing::http_get(port, "/api/scenes/indoor-01/points?max=0").result_int(), 400);
  const json agents = json::parse(testing::http_get(port, "/api/agents").body());
  ASSERT_GE(agents.size(), 2u);
  // The roster's agents, in its order.
  const std::vector<eval::AgentInfo> roster = testing::builtin_roster().agents;
  ASSERT_EQ(agents.size(), roster.size());
  for (size_t i = 0; i < agents.size(); ++i) {
    expect_fields(agents[i], "agent");
    EXPECT_EQ(agents[i]["name"], roster[i].name);
    EXPECT_EQ(agents[i]["description"], roster[i].description);
    EXPECT_EQ(agents[i]["privileged"].get<bool>(), roster[i].privileged);
  }
}

TEST_F(Station, AComparisonFliesEveryAgentOnOneEpisode) {
  auto op = client(true);
  json request = fly_request(0);
  request["op"] = "compare";
  request.erase("agent");
  request["agents"] = {"expert", "goal-follower"};
  request["seed"] = 3;
  op->send(request.dump());
  const json cmp = until(*op, "comparison");
  expect_message_fields(cmp);
  ASSERT_EQ(cmp["flights"].size(), 2u);
  EXPECT_EQ(cmp["flights"][1]["agent"], "goal-follower");
  for (int k = 0; k < 2; ++k) {
    const json ended = until(*op, "event", "ended");
    EXPECT_EQ(ended["flight"], cmp["flights"][k]["flight"]);  // one after another, in order
  }
  const std::string id = cmp["comparison"];
  const json listed = json::parse(testing::http_get(http().port(), "/api/comparisons").body());
  ASSERT_EQ(listed.size(), 1u);
  expect_fields(listed[0], "comparison_summary");
  EXPECT_EQ(listed[0]["comparison"], id);
  EXPECT_EQ(listed[0]["agents"], json({"expert", "goal-follower"}));
  const json detail =
      json::parse(testing::http_get(http().port(), "/api/comparisons/" + id).body());
  expect_fields(detail, "comparison_detail");
  ASSERT_EQ(detail["runs"].size(), 2u);
  for (const json& run : detail["runs"]) {
    expect_fields(run, "comparison_run");
    expect_result_fields(run["result"]);
  }
  EXPECT_EQ(detail["runs"][0]["agent"], "expert");
  EXPECT_EQ(detail["runs"][0]["termination"], "success");
  EXPECT_EQ(detail["runs"][1]["state"], "complete");
  EXPECT_GT(detail["runs"][1]["result"]["trajectory"].size(), 1u);

  // Flying a recorded run again with other agents reuses its episode exactly.
  const int64_t first = detail["runs"][0]["id"];
  op->send(json({{"op", "compare"},
                 {"from", first},
                 {"agents", {"goal-follower", "expert"}},
                 {"speed", 0}})
               .dump());
  const json again = until(*op, "comparison");
  EXPECT_NE(again["comparison"], id);
  for (int k = 0; k < 2; ++k) until(*op, "event", "ended");
  const json redo = json::parse(
      testing::http_get(http().port(), "/api/comparisons/" + again["comparison"].get<std::string>())
          .body());
  EXPECT_EQ(redo["episode"]["start_position"], detail["episode"]["start_position"]);
  EXPECT_EQ(redo["episode"]["goals"], detail["episode"]["goals"]);
  EXPECT_EQ(redo["runs"][1]["termination"], "success");  // the expert again
  EXPECT_EQ(redo["runs"][1]["result"]["steps"], detail["runs"][0]["result"]["steps"]);
  EXPECT_EQ(testing::http_get(http().port(), "/api/comparisons/c99").result_int(), 404);
  EXPECT_EQ(store().list({.comparison = id}).size(), 2u);
}

TEST_F(Station, AnswersEveryOpThatProtocolJsonLists) {
  const json& protocol = protocol_json();
  const std::vector<std::string> client_ops = protocol["client_ops"];
  ASSERT_EQ(client_ops.size(), protocol::kClientOps.size());  // the header is up to date
  auto viewer = client(false);
  for (const std::string& op : client_ops) {
    viewer->send(json({{"op", op}}).dump());
    const json reply = json::parse(viewer->read());
    expect_message_fields(reply);
    const std::string message = reply.value("message", "");
    EXPECT_EQ(message.find("unknown op"), std::string::npos) << op;
    const bool operator_op =
        std::find(protocol["operator_ops"].begin(), protocol["operator_ops"].end(), op) !=
        protocol["operator_ops"].end();
    if (operator_op) {
      EXPECT_NE(message.find("operator token"), std::string::npos) << op;
    } else {
      const std::vector<std::string> server_ops = protocol["server_ops"];
      EXPECT_NE(std::find(server_ops.begin(), server_ops.end(), reply["op"]), server_ops.end());
    }
  }
}

TEST_F(Station, TheOperatorCanStopAFlight) {
  auto op = client(true);
  op->send(fly_request(1.0).dump());  // real time: long enough to stop
  const std::string flight = until(*op, "flight")["flight"];
  // While it flies, its row is valid JSON with no result yet.
  const int record = until(*op, "event", "started")["detail"]["record"];
  const json live = json::parse(
      testing::http_get(http().port(), "/api/episodes/" + std::to_string(record)).body());
  EXPECT_EQ(live["state"], "in_flight");
  EXPECT_TRUE(live["result"].is_null());
  op->send(json({{"op", "stop"}, {"flight", flight}}).dump());
  const json ended = until(*op, "event", "ended");
  EXPECT_EQ(ended["detail"]["termination"], "stopped");
  station().wait_idle();
  EXPECT_EQ(store().list()[0].termination, "stopped");
}

TEST_F(Station, OneOperatorIsInControlAndAnotherCanTakeItOver) {
  auto first = client(true);
  auto second = client(true);
  auto viewer = client(false);
  const auto refused = [&](WsClient& c) {
    return until(c, "error")["message"].get<std::string>().find(
               "is in control: send "
               "take_control") != std::string::npos;
  };
  // Nobody is in control: the first operator to fly takes it, and every client hears so.
  first->send(fly_request(1.0).dump());  // real time: it flies on while the others act
  const json first_holds = until(*first, "control");
  expect_message_fields(first_holds);
  EXPECT_EQ(until(*second, "control"), first_holds);
  EXPECT_EQ(until(*viewer, "control"), first_holds);
  const std::string flight = until(*first, "flight")["flight"];
  // The other operator may not fly, compare or change the speed.
  second->send(fly_request(0).dump());
  EXPECT_TRUE(refused(*second));
  second->send(json({{"op", "speed"}, {"flight", flight}, {"speed", 2}}).dump());
  EXPECT_TRUE(refused(*second));
  // It takes control over explicitly; every client hears the new holder, and the first is refused.
  second->send(json({{"op", "take_control"}}).dump());
  const json second_holds = until(*second, "control");
  EXPECT_NE(second_holds["holder"], first_holds["holder"]);
  EXPECT_EQ(until(*first, "control"), second_holds);
  EXPECT_EQ(until(*viewer, "control"), second_holds);
  first->send(fly_request(0).dump());
  EXPECT_TRUE(refused(*first));
  // Stop is every operator's: the first stops the flight it started.
  first->send(json({{"op", "stop"}, {"flight", flight}}).dump());
  EXPECT_EQ(until(*first, "stopping")["flight"], flight);
  EXPECT_EQ(until(*first, "event", "ended")["detail"]["termination"], "stopped");
  // A new connection's welcome names the holder; closing the holder gives control back.
  WsClient late(http().port());
  late.send(json({{"op", "hello"}}).dump());
  EXPECT_EQ(json::parse(late.read())["control"], second_holds["holder"]);
  second.reset();
  EXPECT_TRUE(until(*first, "control")["holder"].is_null());
  EXPECT_TRUE(until(*viewer, "control")["holder"].is_null());
  first->send(fly_request(0).dump());
  EXPECT_EQ(until(*first, "control")["holder"], first_holds["holder"]);
  until(*first, "flight");
  station().wait_idle();
}

TEST_F(Station, EndedFlightsAreNotKeptForever) {
  auto op = client(true);
  for (int i = 0; i < 4; ++i) {
    op->send(fly_request(0).dump());
    const std::string flight = until(*op, "flight")["flight"];
    for (json e = until(*op, "event", "ended"); e["flight"] != flight;)
      e = until(*op, "event", "ended");
  }
  // serve never calls wait_idle (which reaps too): the next launch reaps the four that ended, and
  // holds the new one (and the last, in the unlikely case that its thread has not marked it done).
  op->send(fly_request(0).dump());
  until(*op, "flight");
  EXPECT_LE(station().flights_held(), 2u);
  station().wait_idle();
  EXPECT_EQ(station().flights_held(), 0u);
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
  // Each field of a fly request, mistyped or out of range, on an otherwise good request.
  const std::vector<std::pair<std::string, json>> bad_fields = {
      {"seed", -1},          {"seed", 1.5},
      {"seed", "7"},         {"mode", "telepathy"},
      {"mode", 3},           {"start", json{1, 1}},
      {"goal_yaw", "north"}, {"start_yaw", "east"},
      {"speed", "fast"},     {"scene", json::array({"indoor-01"})},
      {"agent", nullptr},    {"goal", json::object()}};
  std::vector<std::pair<std::string, std::string>> field_cases;
  for (const auto& [field, value] : bad_fields) {
    json r = fly_request(0);
    r[field] = value;
    field_cases.emplace_back(r.dump(), field);
  }
  const json fifty_agents = {
      {"op", "compare"}, {"agents", std::vector<std::string>(50, "expert")}, {"goal", {1, 1, 1}}};
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{not json", "not a JSON object"},
      {R"({"op":"teleport"})", "unknown op"},
      {R"({"goal":[1,2,3]})", "'op'"},
      {R"({"op":"fly","goal":[NaN,1,1]})", "not a JSON object"},
      {far.dump(), "outside the scene bounds"},
      {unknown_scene.dump(), "unknown scene"},
      {unknown_agent.dump(), "agent: unknown agent 'pilot'"},
      {bad_goal.dump(), "goal"},
      {bad_speed.dump(), "speed"},
      {R"({"op":"stop","flight":"f99"})", "no running flight"},
      {R"({"op":"speed","flight":"f99","speed":2})", "no running flight"},
      {R"({"op":"speed","flight":"f1"})", "speed"},
      {R"({"op":"stop"})", "flight"},
      {R"({"op":"stop","flight":7})", "flight"},
      {R"({"op":"fly","goal":[1e400,1,1]})", "not a JSON object"},  // out of a double's range
      {fifty_agents.dump(), "agents: give 2 to 8"},
      {R"({"op":"compare","agents":["expert"],"goal":[1,1,1]})", "agents"},
      {R"({"op":"compare","agents":["expert","pilot"],"goal":[1,1,1]})",
       "agents: unknown agent 'pilot'"},
      {R"({"op":"compare","from":999,"agents":["expert","expert"]})", "no recorded episode"},
      {R"({"op":"compare","from":1})", "agents"},
      {std::string(1100000, ' '), "over the"},
  };
  std::vector<std::pair<std::string, std::string>> all = cases;
  all.insert(all.end(), field_cases.begin(), field_cases.end());
  for (const auto& [message, expected] : all) {
    op->send(message);
    const json reply = json::parse(op->read());
    EXPECT_EQ(reply["op"], "error") << message.substr(0, 60);
    const std::string said = reply["message"].get<std::string>();
    EXPECT_NE(said.find(expected), std::string::npos)
        << message.substr(0, 60) << " -> " << reply.dump();
    // A browser is told the request's fields, never a command-line flag.
    EXPECT_EQ(said.find("--"), std::string::npos) << said;
  }
  op->send_binary("\x01\x02");
  EXPECT_NE(json::parse(op->read())["message"].get<std::string>().find("binary"),
            std::string::npos);
  // Invalid UTF-8 in a text frame fails that connection (RFC 6455: close code 1007), and only it.
  {
    auto broken = client(true);
    broken->send("{\"op\":\"ping\",\"x\":\"\xff\"}");
    EXPECT_ANY_THROW(broken->read());
    EXPECT_EQ(broken->close_code(), 1007);
  }
  // Both clients still work, and the other one saw none of those errors.
  op->send(R"({"op":"ping"})");
  EXPECT_EQ(json::parse(op->read())["op"], "pong");
  other->send(R"({"op":"ping"})");
  EXPECT_EQ(json::parse(other->read())["op"], "pong");
  EXPECT_TRUE(store().list().empty());
}

}  // namespace
}  // namespace skytopia::server::station
