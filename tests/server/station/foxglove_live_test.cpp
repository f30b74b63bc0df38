// The live Foxglove endpoint through the station's real edge: both subprotocols negotiated on /ws,
// serverInfo and the channels advertised with the MCAP export's topics and schemas, a /camera
// subscription's first message during a flight decoded to a JPEG, the goal latched for a client
// that subscribes after the start, and bad input (malformed JSON, unknown ops and channels, binary
// messages, browser ops) answered with a status while the connection and the station go on.
#include "server/station/foxglove_live.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "server/foxglove/flight_channels.h"
#include "server/foxglove/ws_protocol.h"
#include "tests/server/station/builtin_roster.h"
#include "tests/server/station/live_station.h"
#include "tests/server/station/sample_episode.h"
#include "tests/server/station/ws_test_client.h"

namespace skytopia::server::station {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::WsClient;

constexpr const char* kToken = "foxglove-suite-token";

// A Message Data frame taken apart.
struct MessageData {
  uint32_t subscription = 0;
  uint64_t timestamp = 0;
  std::string payload;
};

MessageData parse_message_data(const std::string& m) {
  EXPECT_GE(m.size(), foxglove::kMessageDataHeaderBytes);
  if (m.size() < foxglove::kMessageDataHeaderBytes) return {};
  EXPECT_EQ(static_cast<uint8_t>(m[0]), 0x01);
  const auto le = [&](size_t at, int bytes) {
    uint64_t v = 0;
    for (int k = 0; k < bytes; ++k) v |= uint64_t{static_cast<uint8_t>(m[at + k])} << (8 * k);
    return v;
  };
  return {static_cast<uint32_t>(le(1, 4)), le(5, 8), m.substr(foxglove::kMessageDataHeaderBytes)};
}

// Standard base64 (with padding) decoded; the test fails on a character outside the alphabet.
std::string from_base64(const std::string& text) {
  const std::string digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  uint32_t acc = 0;
  int bits = 0;
  for (char c : text) {
    if (c == '=') break;
    const size_t v = digits.find(c);
    EXPECT_NE(v, std::string::npos) << "not base64: " << c;
    acc = acc << 6 | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>(acc >> bits & 0xFF);
    }
  }
  return out;
}

class FoxgloveLiveTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path cache = fs::path(::testing::TempDir()) / "foxglove_live_cache";
    setenv("SKYTOPIA_CACHE_DIR", cache.c_str(), 1);
    episode_ = new eval::Episode(skytopia::testing::sample_episode("indoor-01", 5));
  }
  static void TearDownTestSuite() { delete episode_; }

  void SetUp() override {
    db_ = fs::path(::testing::TempDir()) /
          (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".db");
    fs::remove(db_);
    StationOptions so;
    so.agents = testing::builtin_roster();
    so.token = kToken;
    so.version = "test";
    so.renderer = "cpu";
    so.render_threads = 2;
    live_ = std::make_unique<testing::LiveStation>(db_, so);
  }
  void TearDown() override { live_.reset(); }
  int port() const { return live_->http->port(); }

  // A Foxglove client past serverInfo and advertise; the advertised channels by topic.
  std::unique_ptr<WsClient> foxglove_client(std::map<std::string, json>* channels,
                                            const std::string& offer = "foxglove.sdk.v1") {
    auto c = std::make_unique<WsClient>(port(), "", offer);
    const json info = json::parse(c->read());
    EXPECT_EQ(info["op"], "serverInfo");
    const json advertise = json::parse(c->read());
    EXPECT_EQ(advertise["op"], "advertise");
    for (const json& ch : advertise["channels"]) (*channels)[ch["topic"]] = ch;
    return c;
  }
  // A browser operator that flies the sample episode.
  std::unique_ptr<WsClient> fly(double speed) {
    auto op = std::make_unique<WsClient>(port());
    op->send(json({{"op", "hello"}, {"token", kToken}}).dump());
    EXPECT_EQ(json::parse(op->read())["role"], "operator");
    const eval::Episode& e = *episode_;
    op->send(json({{"op", "fly"},
                   {"scene", "indoor-01"},
                   {"agent", "expert"},
                   {"mode", "point"},
                   {"start", {e.start_position.x(), e.start_position.y(), e.start_position.z()}},
                   {"goal", {e.goal_position.x(), e.goal_position.y(), e.goal_position.z()}},
                   {"speed", speed}})
                 .dump());
    return op;
  }
  static void subscribe(WsClient& c, uint32_t id, const json& channel) {
    c.send(
        json({{"op", "subscribe"}, {"subscriptions", {{{"id", id}, {"channelId", channel["id"]}}}}})
            .dump());
  }
  // The next binary message, skipping none: a text here fails the test.
  static MessageData next_message(WsClient& c) {
    bool binary = false;
    const std::string m = c.read(&binary);
    EXPECT_TRUE(binary) << m;
    return parse_message_data(m);
  }
  static json next_status(WsClient& c) {
    bool binary = false;
    std::string m = c.read(&binary);
    while (binary) m = c.read(&binary);
    const json j = json::parse(m);
    EXPECT_EQ(j["op"], "status") << m;
    return j;
  }
  // A browser viewer's hello answered: the station still serves the browser protocol.
  void expect_station_serves_browsers() {
    WsClient browser(port());
    browser.send(R"({"op":"hello"})");
    EXPECT_EQ(json::parse(browser.read())["op"], "welcome");
  }

  static eval::Episode* episode_;
  fs::path db_;
  std::unique_ptr<testing::LiveStation> live_;
};
eval::Episode* FoxgloveLiveTest::episode_ = nullptr;

TEST_F(FoxgloveLiveTest, EachSubprotocolGetsServerInfoAndTheFlightChannels) {
  for (const std::string_view name : foxglove::kSubprotocols) {
    WsClient c(port(), "", std::string(name));
    EXPECT_EQ(c.subprotocol(), name);
    const json info = json::parse(c.read());
    EXPECT_EQ(info["op"], "serverInfo");
    EXPECT_EQ(info["name"], "skytopia test");
    EXPECT_EQ(info["capabilities"], json::array());  // nothing but watching
    EXPECT_TRUE(info["sessionId"].is_string());
    EXPECT_EQ(info["metadata"]["role"], "viewer");
    const json advertise = json::parse(c.read());
    ASSERT_EQ(advertise["op"], "advertise");
    std::map<std::string, std::string> schema_of;
    std::set<uint32_t> ids;
    for (const json& ch : advertise["channels"]) {
      schema_of[ch["topic"]] = ch["schemaName"];
      ids.insert(ch["id"].get<uint32_t>());
      EXPECT_EQ(ch["encoding"], "json");
      EXPECT_EQ(ch["schemaEncoding"], "jsonschema");
      const json schema = json::parse(ch["schema"].get<std::string>());
      EXPECT_EQ(schema["title"], ch["schemaName"]);
    }
    // The MCAP export's channels, one for one, and the scene's.
    ASSERT_EQ(schema_of.size(), foxglove::kChannelKinds + foxglove::kSceneChannelKinds);
    EXPECT_EQ(ids.size(), schema_of.size());
    for (const foxglove::ChannelDef& d : foxglove::flight_channels())
      EXPECT_EQ(schema_of[std::string(d.topic)], d.schema) << d.topic;
    EXPECT_EQ(schema_of["/map"], "foxglove.Grid");
    EXPECT_EQ(schema_of["/points"], "foxglove.PointCloud");
    EXPECT_EQ(schema_of["/camera"], "foxglove.CompressedImage");
    EXPECT_EQ(schema_of["/tf"], "foxglove.FrameTransform");
  }
}

TEST_F(FoxgloveLiveTest, TheFirstSubprotocolOfferedIsChosen) {
  WsClient both(port(), "", "foxglove.websocket.v1, foxglove.sdk.v1");
  EXPECT_EQ(both.subprotocol(), "foxglove.websocket.v1");
  EXPECT_EQ(json::parse(both.read())["op"], "serverInfo");
  WsClient other_first(port(), "", "chat, foxglove.sdk.v1");
  EXPECT_EQ(other_first.subprotocol(), "foxglove.sdk.v1");
  EXPECT_EQ(json::parse(other_first.read())["op"], "serverInfo");
}

TEST_F(FoxgloveLiveTest, WithoutAFoxgloveSubprotocolTheBrowserProtocolIsUnchanged) {
  WsClient browser(port());
  EXPECT_EQ(browser.subprotocol(), "");
  browser.send(R"({"op":"hello"})");
  const json welcome = json::parse(browser.read());
  EXPECT_EQ(welcome["op"], "welcome");
  EXPECT_EQ(welcome["role"], "viewer");
}

TEST_F(FoxgloveLiveTest, ACameraSubscriptionGetsJpegFramesDuringAFlight) {
  std::map<std::string, json> channels;
  auto fox = foxglove_client(&channels);
  subscribe(*fox, 7, channels.at("/camera"));
  auto op = fly(1.0);
  const MessageData m = next_message(*fox);
  EXPECT_EQ(m.subscription, 7u);
  EXPECT_GT(m.timestamp, 1'600'000'000'000'000'000ull);  // a wall-clock time (after 2020), in ns
  const json image = json::parse(m.payload);
  EXPECT_EQ(image["format"], "jpeg");
  EXPECT_EQ(image["frame_id"], "camera");
  EXPECT_EQ(image["timestamp"]["sec"].get<uint64_t>(), m.timestamp / 1'000'000'000);
  const std::string jpeg = from_base64(image["data"]);
  ASSERT_GE(jpeg.size(), 4u);
  EXPECT_EQ(static_cast<uint8_t>(jpeg[0]), 0xFF);
  EXPECT_EQ(static_cast<uint8_t>(jpeg[1]), 0xD8);
  EXPECT_EQ(static_cast<uint8_t>(jpeg[jpeg.size() - 2]), 0xFF);  // and ends with EOI
  EXPECT_EQ(static_cast<uint8_t>(jpeg[jpeg.size() - 1]), 0xD9);

  // A client that subscribes after the start still gets the goal, and then poses.
  std::map<std::string, json> late_channels;
  auto late = foxglove_client(&late_channels);
  subscribe(*late, 1, late_channels.at("/goal"));
  const json goal = json::parse(next_message(*late).payload);
  EXPECT_EQ(goal["frame_id"], "world");
  EXPECT_NEAR(goal["pose"]["position"]["x"].get<double>(), episode_->goal_position.x(), 1e-4);
  EXPECT_NEAR(goal["pose"]["position"]["y"].get<double>(), episode_->goal_position.y(), 1e-4);
  // And the scene: its occupancy grid and its points.
  subscribe(*late, 3, late_channels.at("/map"));
  const json grid = json::parse(next_message(*late).payload);
  const int columns = grid["column_count"];
  EXPECT_GT(columns, 10);
  EXPECT_EQ(grid["row_stride"], columns);
  const std::string cells = from_base64(grid["data"]);
  ASSERT_EQ(cells.size() % columns, 0u);
  EXPECT_GT(cells.size() / columns, 10u);
  std::set<int> values(cells.begin(), cells.end());
  EXPECT_EQ(values, (std::set<int>{0, 100}));  // free and blocked cells both
  subscribe(*late, 4, late_channels.at("/points"));
  const json cloud = json::parse(next_message(*late).payload);
  EXPECT_EQ(cloud["point_stride"], 16);
  const std::string points = from_base64(cloud["data"]);
  EXPECT_EQ(points.size() % 16, 0u);
  EXPECT_GT(points.size() / 16, 1000u);
  EXPECT_LE(points.size() / 16, 30000u);
  subscribe(*late, 2, late_channels.at("/pose"));
  const MessageData pose = next_message(*late);
  EXPECT_EQ(pose.subscription, 2u);
  EXPECT_TRUE(json::parse(pose.payload)["pose"]["orientation"].contains("w"));
  // Unsubscribed, the camera stops: what is already queued may still come, then nothing but
  // the answer to the next (bad) op.
  fox->send(R"({"op":"unsubscribe","subscriptionIds":[7]})");
  fox->send(R"({"op":"unsubscribe","subscriptionIds":[7]})");
  EXPECT_NE(next_status(*fox)["message"].get<std::string>().find("unknown subscription 7"),
            std::string::npos);
}

TEST_F(FoxgloveLiveTest, BadInputGetsAStatusAndTheConnectionLives) {
  std::map<std::string, json> channels;
  auto fox = foxglove_client(&channels);
  const auto expect_status = [&](const std::string& send, const std::string& mentions) {
    fox->send(send);
    const json status = next_status(*fox);
    EXPECT_EQ(status["level"], 2);
    EXPECT_NE(status["message"].get<std::string>().find(mentions), std::string::npos)
        << status["message"];
  };
  expect_status("{\"op\":\"subscribe\",\"subscriptions\":[", "malformed JSON");
  expect_status("not json at all", "malformed JSON");
  expect_status(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":4242}]})",
                "unknown channel 4242");
  expect_status(R"({"op":"advertise","channels":[{"id":1,"topic":"/cmd","encoding":"json"}]})",
                "'advertise' is not supported");
  fox->send_binary(std::string("\x01\x01\x00\x00\x00{}", 7));
  EXPECT_NE(next_status(*fox)["message"].get<std::string>().find("binary message"),
            std::string::npos);
  // The browser protocol's ops mean nothing here, whatever token comes with them: a Foxglove
  // client only watches.
  expect_status(json({{"op", "hello"}, {"token", kToken}}).dump(), "'hello' is not supported");
  expect_status(R"({"op":"fly","scene":"indoor-01","agent":"expert"})", "'fly' is not supported");
  EXPECT_EQ(live_->station->flights_held(), 0u);
  // Still connected and served: a valid subscription answers nothing, the next bad one a status.
  subscribe(*fox, 3, channels.at("/telemetry"));
  expect_status(R"({"op":"subscribe","subscriptions":[{"id":3,"channelId":1}]})",
                "subscription id 3 is in use");
  expect_station_serves_browsers();
}

TEST_F(FoxgloveLiveTest, AClientThatNeverReadsHoldsUpNoFlight) {
  std::map<std::string, json> channels;
  auto stuck = foxglove_client(&channels);
  uint32_t id = 0;
  for (const auto& [topic, channel] : channels) subscribe(*stuck, id++, channel);
  auto op = fly(0.0);  // as fast as possible, so only the outgoing queues can hold it
  for (;;) {
    bool binary = false;
    const std::string m = op->read(&binary);
    if (binary) continue;
    const json j = json::parse(m);
    if (j["op"] == "event" && j["kind"] != "started") {
      EXPECT_EQ(j["kind"], "ended");
      break;
    }
  }
  expect_station_serves_browsers();
}

}  // namespace
}  // namespace skytopia::server::station
