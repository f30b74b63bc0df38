// The HTTP and WebSocket edge with a scripted handler: files, the API route, origin checks, the
// message cap, subprotocols, and a slow client's dropped frames, per lane too. Clients are Beast's
// own synchronous ones.
#include "server/station/http_server.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "tests/server/station/ws_test_client.h"

namespace skytopia::server::station {
namespace {

namespace fs = std::filesystem;

// Echoes text back, answers /api/ping, and keeps the last connection.
class EchoHandler : public ServerHandler {
 public:
  HttpResponse http(const HttpRequest& r) override {
    if (r.target == "/api/ping") return {200, "application/json", R"({"pong":true})", nullptr};
    return {404, "application/json", R"({"error":"no route"})", nullptr};
  }
  void ws_open(const std::shared_ptr<WsConnection>& c) override {
    std::lock_guard<std::mutex> lock(mutex);
    last = c;
    protocol = c->subprotocol();
    ++opened;
  }
  void ws_text(const std::shared_ptr<WsConnection>& c, std::string_view text) override {
    c->send_text("echo:" + std::string(text));
  }
  void ws_binary(const std::shared_ptr<WsConnection>& c, size_t bytes) override {
    c->send_text("binary:" + std::to_string(bytes));
  }
  void ws_close(const std::shared_ptr<WsConnection>&) override { ++closed; }
  std::vector<std::string> subprotocols() const override { return {"echo.v2", "echo.v1"}; }
  std::shared_ptr<WsConnection> connection() {
    std::lock_guard<std::mutex> lock(mutex);
    return last.lock();
  }
  std::mutex mutex;
  std::weak_ptr<WsConnection> last;  // a connection must not outlive its server
  std::string protocol;              // the last connection's subprotocol
  std::atomic<int> opened{0}, closed{0};
};

class HttpServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(::testing::TempDir()) / "http_server_static";
    fs::create_directories(root_);
    std::ofstream(root_ / "index.html") << "<html>skytopia</html>";
    std::ofstream(root_ / "app.js") << "console.log(1)";
    ServerOptions o;
    o.port = 0;
    o.static_dir = root_.string();
    o.max_message = 1000;
    o.refused_origin = [this](const std::string& origin) {
      std::lock_guard<std::mutex> lock(refused_lock_);
      refused_.push_back(origin);
    };
    server_ = std::make_unique<HttpServer>(o, &handler_);
    server_->start();
  }
  void TearDown() override { server_->stop(); }

  testing::HttpReply get(const std::string& target) {
    return testing::http_get(server_->port(), target);
  }
  std::unique_ptr<testing::WsClient> connect(const std::string& origin = "") {
    return std::make_unique<testing::WsClient>(server_->port(), origin);
  }

  fs::path root_;
  std::mutex refused_lock_;
  std::vector<std::string> refused_;  // the origins refused_origin told
  EchoHandler handler_;
  std::unique_ptr<HttpServer> server_;
};

TEST_F(HttpServerTest, ServesFilesAndTheApiAndNothingOutsideTheRoot) {
  auto index = get("/");
  EXPECT_EQ(index.result_int(), 200);
  EXPECT_EQ(index.body(), "<html>skytopia</html>");
  EXPECT_EQ(index.content_type, "text/html; charset=utf-8");
  EXPECT_EQ(get("/app.js").content_type, "text/javascript");
  EXPECT_EQ(get("/api/ping").body(), R"({"pong":true})");
  EXPECT_EQ(get("/api/nothing").result_int(), 404);
  EXPECT_EQ(get("/missing.css").result_int(), 404);
  EXPECT_EQ(get("/../../etc/passwd").result_int(), 404);
}

TEST_F(HttpServerTest, WebSocketEchoesText) {
  auto ws = connect("http://127.0.0.1:" + std::to_string(server_->port()));
  ws->send("hello");
  EXPECT_EQ(ws->read(), "echo:hello");
  ws->send_binary(std::string(10, 'x'));
  EXPECT_EQ(ws->read(), "binary:10");
  EXPECT_EQ(handler_.opened.load(), 1);
}

TEST_F(HttpServerTest, AForeignOriginIsRefused) {
  EXPECT_THROW(connect("http://evil.example"), std::runtime_error);  // the handshake fails
  EXPECT_EQ(handler_.opened.load(), 0);
  {
    std::lock_guard<std::mutex> lock(refused_lock_);
    EXPECT_EQ(refused_, std::vector<std::string>{"http://evil.example"});
  }
  EXPECT_TRUE(origin_allowed("http://localhost:8080", "127.0.0.1", 8080, {}));
  EXPECT_FALSE(origin_allowed("http://localhost:8081", "127.0.0.1", 8080, {}));
  EXPECT_TRUE(origin_allowed("https://lab.example", "127.0.0.1", 8080, {"https://lab.example"}));
}

TEST_F(HttpServerTest, AnOversizedMessageGetsAnErrorAndTheClientStays) {
  auto ws = connect();
  ws->send(std::string(2000, 'a'));  // over the 1000-byte cap, under 4x
  const std::string reply = ws->read();
  EXPECT_NE(reply.find("\"op\":\"error\""), std::string::npos) << reply;
  EXPECT_NE(reply.find("2000 bytes"), std::string::npos) << reply;
  ws->send("still here");
  EXPECT_EQ(ws->read(), "echo:still here");
  // Far over the cap: that client is closed, and others still connect.
  // (The server may close before the client has even finished writing.)
  EXPECT_THROW(
      {
        ws->send(std::string(10000, 'b'));
        ws->read();
      },
      std::runtime_error);  // the connection is gone
  auto other = connect();
  other->send("next");
  EXPECT_EQ(other->read(), "echo:next");
}

TEST_F(HttpServerTest, ASlowClientLosesDroppableFramesOnly) {
  auto ws = connect();
  ws->send("hi");
  EXPECT_EQ(ws->read(), "echo:hi");
  std::shared_ptr<WsConnection> c = handler_.connection();
  ASSERT_TRUE(c);
  // 64 MB of video to a client that reads nothing: the socket fills and frames are dropped.
  const auto frame = std::make_shared<const std::vector<uint8_t>>(1 << 20, 7);
  for (int i = 0; i < 64; ++i) c->send_binary(frame, true);
  c->send_text("last");
  for (int i = 0; i < 200 && c->dropped() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_GT(c->dropped(), 0u);
  // What does arrive is whole frames, then the text, which is never dropped.
  int frames = 0;
  for (;;) {
    bool binary = false;
    const std::string m = ws->read(&binary);
    if (!binary) {
      EXPECT_EQ(m, "last");
      break;
    }
    EXPECT_EQ(m.size(), size_t{1} << 20);
    ++frames;
  }
  EXPECT_EQ(frames + static_cast<int>(c->dropped()), 64);
}

TEST(ChooseSubprotocol, TheFirstOfferedThatIsSpoken) {
  const std::vector<std::string> spoken = {"foxglove.sdk.v1", "foxglove.websocket.v1"};
  EXPECT_EQ(choose_subprotocol("foxglove.websocket.v1", spoken), "foxglove.websocket.v1");
  EXPECT_EQ(choose_subprotocol("foxglove.websocket.v1, foxglove.sdk.v1", spoken),
            "foxglove.websocket.v1");
  EXPECT_EQ(choose_subprotocol("chat,\tfoxglove.sdk.v1 ", spoken), "foxglove.sdk.v1");
  EXPECT_EQ(choose_subprotocol("chat", spoken), "");
  EXPECT_EQ(choose_subprotocol("", spoken), "");
  EXPECT_EQ(choose_subprotocol(" , ,", spoken), "");
  EXPECT_EQ(choose_subprotocol("foxglove.sdk.v1x", spoken), "");
  EXPECT_EQ(choose_subprotocol("foxglove.sdk.v1", {}), "");
}

TEST_F(HttpServerTest, ASubprotocolTheHandlerSpeaksIsChosenAndEchoed) {
  auto ws = std::make_unique<testing::WsClient>(server_->port(), "", "chat, echo.v1, echo.v2");
  EXPECT_EQ(ws->subprotocol(), "echo.v1");
  ws->send("hi");
  EXPECT_EQ(ws->read(), "echo:hi");
  {
    std::lock_guard<std::mutex> lock(handler_.mutex);
    EXPECT_EQ(handler_.protocol, "echo.v1");
  }
  auto plain = connect();
  EXPECT_EQ(plain->subprotocol(), "");
  plain->send("x");
  EXPECT_EQ(plain->read(), "echo:x");
  std::lock_guard<std::mutex> lock(handler_.mutex);
  EXPECT_EQ(handler_.protocol, "");
}

TEST_F(HttpServerTest, EachLaneDropsOnlyItsOwnOldest) {
  auto ws = connect();
  ws->send("hi");
  EXPECT_EQ(ws->read(), "echo:hi");
  std::shared_ptr<WsConnection> c = handler_.connection();
  ASSERT_TRUE(c);
  // Lane 1 floods a client that reads nothing; lane 2's few messages come after, within its own
  // capacity, and must all arrive.
  const auto big = std::make_shared<const std::vector<uint8_t>>(1 << 20, 1);
  const auto small = std::make_shared<const std::vector<uint8_t>>(16, 2);
  for (int i = 0; i < 64; ++i) c->send_binary_lane(big, 1, 2);
  for (int i = 0; i < 3; ++i) c->send_binary_lane(small, 2, 3);
  c->send_text("last");
  for (int i = 0; i < 200 && c->dropped() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_GT(c->dropped(), 0u);
  int bigs = 0, smalls = 0;
  for (;;) {
    bool binary = false;
    const std::string m = ws->read(&binary);
    if (!binary) {
      EXPECT_EQ(m, "last");
      break;
    }
    ++(m.size() == (size_t{1} << 20) ? bigs : smalls);
  }
  EXPECT_EQ(smalls, 3);
  EXPECT_EQ(bigs + static_cast<int>(c->dropped()), 64);
}

TEST_F(HttpServerTest, ADiscardedLaneSendsNoMoreOfWhatWaited) {
  auto ws = connect();
  ws->send("hi");
  EXPECT_EQ(ws->read(), "echo:hi");
  std::shared_ptr<WsConnection> c = handler_.connection();
  ASSERT_TRUE(c);
  // 64 MB in a lane roomy enough to drop nothing: without the discard all of it would come.
  const auto big = std::make_shared<const std::vector<uint8_t>>(1 << 20, 1);
  const auto small = std::make_shared<const std::vector<uint8_t>>(16, 2);
  for (int i = 0; i < 64; ++i) c->send_binary_lane(big, 1, 100);
  c->discard_lane(1);
  c->send_binary_lane(small, 1, 100);  // after the discard: it comes
  c->send_text("last");
  int bigs = 0, smalls = 0;
  for (;;) {
    bool binary = false;
    const std::string m = ws->read(&binary);
    if (!binary) {
      EXPECT_EQ(m, "last");
      break;
    }
    ++(m.size() == (size_t{1} << 20) ? bigs : smalls);
  }
  EXPECT_LT(bigs, 64);  // only what was being written when the discard came
  EXPECT_EQ(smalls, 1);
  EXPECT_EQ(c->dropped(), 0u);
}

}  // namespace
}  // namespace skytopia::server::station
