// The HTTP edge as a hostile client meets it, byte for byte: requests its parser refuses, methods
// and ranges it does not serve, bad WebSocket handshakes, fragmented and oversized messages, slow
// and idle clients, and a server out of file descriptors. Each
// case must end with a clear status to that client (or, for one that sends nothing, a closed
// connection) and the server still answering everyone else. hostile_client_test.cpp has the
// station's own cases; every case tried is listed in one of the two.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "server/station/http_server.h"
#include "tests/server/station/ws_test_client.h"

namespace skytopia::server::station {
namespace {

namespace fs = std::filesystem;
using testing::RawConnection;

constexpr int kTimeoutS = 2;  // the edge's request_timeout_s here, so that slow clients end soon
constexpr double kPatienceS = 30;     // how long a test waits for the server to close a connection
constexpr size_t kMaxMessage = 1000;  // the edge's max_message here

class OneRoute : public ServerHandler {
 public:
  HttpResponse http(const HttpRequest& r) override {
    if (r.method != "GET") return {405, "application/json", R"({"message":"only GET"})", nullptr};
    return {200, "application/json", R"({"pong":true})", nullptr};
  }
  void ws_open(const std::shared_ptr<WsConnection>&) override {}
  void ws_text(const std::shared_ptr<WsConnection>& c, std::string_view text) override {
    c->send_text("echo:" + std::to_string(text.size()));
  }
  void ws_binary(const std::shared_ptr<WsConnection>& c, size_t) override {
    c->send_text("binary");
  }
  void ws_close(const std::shared_ptr<WsConnection>&) override {}
};

class HostileHttp : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path root = fs::path(::testing::TempDir()) / "hostile_http";
    fs::create_directories(root);
    std::ofstream(root / "index.html") << "<html>station</html>";
    ServerOptions o;
    o.port = 0;
    o.static_dir = root.string();
    o.request_timeout_s = kTimeoutS;
    o.max_message = kMaxMessage;
    server_ = std::make_unique<HttpServer>(o, &handler_);
    server_->start();
  }
  void TearDown() override { server_->stop(); }

  int port() const { return server_->port(); }
  // Sends `request` on its own connection; everything the server answered before closing it.
  std::string exchange(const std::string& request) {
    RawConnection c(port());
    c.send(request);
    return c.until_closed(kPatienceS).value_or("(still open)");
  }
  // The status of a raw answer, 0 when there was none.
  static int status_of(const std::string& answer) {
    if (answer.rfind("HTTP/1.", 0) != 0 || answer.size() < 12) return 0;
    return std::stoi(answer.substr(9, 3));
  }
  void expect_still_serving() {
    EXPECT_EQ(testing::http_get(port(), "/").body(), "<html>station</html>");
    EXPECT_EQ(testing::http_get(port(), "/api/ping").status, 200);
  }

  OneRoute handler_;
  std::unique_ptr<HttpServer> server_;
};

TEST_F(HostileHttp, RequestsTheParserRefusesGetAStatusThatSaysWhy) {
  const std::string ok_line = "GET / HTTP/1.1\r\nHost: a\r\n";
  struct Case {
    std::string request;
    int status;
    std::string says;
  };
  const std::vector<Case> cases = {
      {"GARBAGE\r\n\r\n", 400, "malformed"},
      {"GET\r\n\r\n", 400, "malformed"},
      {"GET /\r\n\r\n", 400, "malformed"},
      {"GET / FTP/1.1\r\n\r\n", 400, "malformed"},
      {"GET / HTTP/1.9\r\n\r\n", 400, "bad version"},
      {"GET / HTTP/1.1\r\nBad Header\r\n\r\n", 400, "malformed"},
      {"GET / HTTP/1.1\r\n: no name\r\n\r\n", 400, "malformed"},
      {"GET / HTTP/1.1\r\nContent-Length: -1\r\n\r\n", 400, "malformed"},
      {"GET / HTTP/1.1\r\nContent-Length: 5\r\nContent-Length: 6\r\n\r\nhello", 400, "malformed"},
      {"GET / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n", 400, "malformed"},
      {std::string("\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03", 11) + "\r\n\r\n", 400,
       "malformed"},  // a TLS ClientHello on the plain port
      {"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n", 400, "bad version"},  // HTTP/2's preface
      {"GET /" + std::string(20000, 'a') + " HTTP/1.1\r\n\r\n", 431, "header over 8192"},
      {ok_line + "X-Big: " + std::string(9000, 'b') + "\r\n\r\n", 431, "header over 8192"},
      {ok_line +
           [] {
             std::string many;
             for (int i = 0; i < 1000; ++i) many += "X-Header-" + std::to_string(i) + ": value\r\n";
             return many;
           }() +
           "\r\n",
       431, "header over 8192"},
      {"POST /api/ping HTTP/1.1\r\nContent-Length: 99999999999\r\n\r\n", 413, "body over"},
      {"POST /api/ping HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\nFFFFFFFFF\r\n", 413,
       "body over"},
  };
  for (const Case& c : cases) {
    const std::string answer = exchange(c.request);
    const std::string shown = c.request.substr(0, 40);
    EXPECT_EQ(status_of(answer), c.status) << shown << " → " << answer.substr(0, 80);
    EXPECT_NE(answer.find(c.says), std::string::npos) << shown << " → " << answer.substr(0, 200);
  }
  expect_still_serving();
}

TEST_F(HostileHttp, MethodsAndRangesItDoesNotServe) {
  for (const char* method : {"POST", "PUT", "DELETE", "OPTIONS", "TRACE", "PATCH", "BREW"}) {
    const std::string file = exchange(std::string(method) + " / HTTP/1.1\r\nHost: a\r\n" +
                                      "Content-Length: 0\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(status_of(file), 405) << method << " " << file.substr(0, 80);
    const std::string api = exchange(std::string(method) + " /api/ping HTTP/1.1\r\nHost: a\r\n" +
                                     "Content-Length: 0\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(status_of(api), 405) << method << " " << api.substr(0, 80);
  }
  // HEAD gets the headers a GET would, with no body after them.
  const std::string head = exchange("HEAD / HTTP/1.1\r\nHost: a\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(status_of(head), 200);
  EXPECT_NE(head.find("Content-Length: 20\r\n"), std::string::npos) << head;
  EXPECT_EQ(head.substr(head.size() - 4), "\r\n\r\n") << head;
  // Ranges are not served: any Range header, sane or not, gets the whole file.
  std::string many_ranges = "bytes=";
  for (int i = 0; i < 1000; ++i) many_ranges += std::to_string(i) + "-" + std::to_string(i) + ",";
  for (const std::string& range : {std::string("bytes=5-2"), std::string("bytes=0-999999999999"),
                                   std::string("bytes=-"), std::string("pages=1-2"), many_ranges}) {
    const std::string answer =
        exchange("GET / HTTP/1.1\r\nHost: a\r\nRange: " + range + "\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(status_of(answer), 200) << range.substr(0, 40);
    EXPECT_NE(answer.find("<html>station</html>"), std::string::npos) << range.substr(0, 40);
  }
  expect_still_serving();
}

TEST_F(HostileHttp, BadWebSocketHandshakesAreRefused) {
  const std::string upgrade = "Host: a\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n";
  const std::string key = "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n";
  const std::vector<std::pair<std::string, int>> cases = {
      {"GET /ws HTTP/1.1\r\n" + upgrade + "Sec-WebSocket-Version: 13\r\n\r\n", 400},  // no key
      {"GET /ws HTTP/1.1\r\n" + upgrade + key + "\r\n", 400},                         // no version
      {"GET /ws HTTP/1.1\r\n" + upgrade + key + "Sec-WebSocket-Version: 8\r\n\r\n", 426},
      // HTTP/1.0 cannot upgrade: it is a request for a file called ws.
      {"GET /ws HTTP/1.0\r\n" + upgrade + key + "Sec-WebSocket-Version: 13\r\n\r\n", 404},
      {"GET /other HTTP/1.1\r\n" + upgrade + key + "Sec-WebSocket-Version: 13\r\n\r\n", 404},
      {"GET /ws HTTP/1.1\r\n" + upgrade + key +
           "Sec-WebSocket-Version: 13\r\nOrigin: https://evil.example\r\n\r\n",
       403},
  };
  for (const auto& [request, expected] : cases) {
    const std::string answer = exchange(request);
    EXPECT_EQ(status_of(answer), expected) << request << " → " << answer.substr(0, 80);
  }
  expect_still_serving();
}

TEST_F(HostileHttp, FragmentedAndOversizedMessagesAreCappedWhole) {
  testing::WsClient ws(port());
  ws.send_fragments({"{\"op\":", std::string(100, ' '), "\"ping\"}"});
  EXPECT_EQ(ws.read(), "echo:113");  // joined before the handler sees it
  // Over max_message in small fragments: an error, and the client stays.
  ws.send_fragments(std::vector<std::string>(20, std::string(100, 'x')));
  EXPECT_NE(ws.read().find("over the 1000-byte limit"), std::string::npos);
  ws.send_binary("\x01\x02");
  EXPECT_EQ(ws.read(), "binary");
  ws.send("still here");
  EXPECT_EQ(ws.read(), "echo:10");
  // Over four times the limit, even in fragments, the message is not buffered: it is closed.
  testing::WsClient flood(port());
  try {
    flood.send_fragments(std::vector<std::string>(50, std::string(100, 'x')));
    flood.read();
    ADD_FAILURE() << "a 5000-byte message was read";
  } catch (const std::exception&) {
    EXPECT_EQ(flood.close_code(), 1009);  // "message too big"
  }
  ws.send("others go on");
  EXPECT_EQ(ws.read(), "echo:12");
}

TEST_F(HostileHttp, SlowAndIdleClientsAreClosedAndHoldUpNobody) {
  std::vector<std::unique_ptr<RawConnection>> slow, idle, kept;
  for (int i = 0; i < 48; ++i) {
    // Half a request, the rest never sent (slowloris).
    slow.push_back(std::make_unique<RawConnection>(port()));
    slow.back()->send("GET / HTTP/1.1\r\nHost: a\r\nX-Slow: ");
    // Connected, and nothing sent at all.
    idle.push_back(std::make_unique<RawConnection>(port()));
    // One request answered, then the keep-alive connection left idle.
    kept.push_back(std::make_unique<RawConnection>(port()));
    kept.back()->send("GET / HTTP/1.1\r\nHost: a\r\n\r\n");
  }
  expect_still_serving();  // while 144 connections hang
  for (auto* group : {&slow, &idle, &kept})
    for (const std::unique_ptr<RawConnection>& c : *group) {
      const std::optional<std::string> answer = c->until_closed(kPatienceS);
      ASSERT_TRUE(answer) << "the server kept a connection past its request timeout";
      if (group == &kept) {
        EXPECT_EQ(status_of(*answer), 200);
      } else {
        EXPECT_EQ(*answer, "");  // nothing to answer: it is only closed
      }
    }
  expect_still_serving();
}

TEST_F(HostileHttp, OutOfFileDescriptorsItAcceptsAgainOnceSomeAreFree) {
#ifdef __SANITIZE_ADDRESS__  // the asan preset, which is ASan + UBSan
  // UBSan's vptr check tests memory through a pipe, so in a process with no descriptor left it
  // reports valid Asio error categories as invalid. The dev and tsan builds run this test.
  GTEST_SKIP() << "UBSan's vptr check needs a file descriptor of its own";
#endif
  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &saved), 0);
  int open_now = 0;
  for ([[maybe_unused]] const auto& fd : fs::directory_iterator("/proc/self/fd")) ++open_now;
  // Room for a few connections: this process holds both ends of each.
  rlimit low = saved;
  low.rlim_cur = static_cast<rlim_t>(open_now + 16);
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &low), 0);
  // Nothing in this window may throw: even a sanitizer's report needs a descriptor.
  std::vector<std::unique_ptr<RawConnection>> hog;
  for (int i = 0; i < 64; ++i) {
    std::unique_ptr<RawConnection> c = RawConnection::open(port());
    if (!c) break;  // this side ran out too: enough
    hog.push_back(std::move(c));
  }
  // Let the server's accept meet the limit, then free every descriptor.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  hog.clear();
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &saved), 0);
  RawConnection c(port());
  c.send("GET / HTTP/1.1\r\nHost: a\r\nConnection: close\r\n\r\n");
  const std::optional<std::string> answer = c.until_closed(kPatienceS);
  ASSERT_TRUE(answer) << "the server stopped accepting after running out of descriptors";
  EXPECT_EQ(status_of(*answer), 200);
}

}  // namespace
}  // namespace skytopia::server::station
