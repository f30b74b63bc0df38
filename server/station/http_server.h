// The ground station's network edge: HTTP (static files and a JSON API) and WebSocket sessions on
// one port, with Boost.Beast. It knows nothing of flights; a ServerHandler gives it meaning.
//
//   station::HttpServer http({.host = "127.0.0.1", .port = 8080, .static_dir = "web/dist"},
//   &handler); http.start();                              // accepts on its own threads
//   ... conn->send_text(json) from any thread ...
//   http.stop();
//
// Requests to /api/... go to ServerHandler::http; /ws upgrades to a WebSocket whose messages go to
// ws_text / ws_binary; everything else is a file under static_dir (index.html for "/"), found by
// static_files.h, which never leaves static_dir. The Origin
// of a WebSocket upgrade must be the server's own (or one of allowed_origins): browsers on other
// sites cannot drive a local drone. Messages over max_message bytes are refused with an error to
// that client, which stays connected; much larger ones (over 4x) close it. Each connection has its
// own outgoing queue: messages marked droppable (video frames, telemetry) are dropped oldest-first
// when more than max_queued_binary frames or max_queued_text texts wait, the rest (events, errors)
// always arrive, so a slow browser never holds the server or grows its memory. Binary messages
// sent in a lane (send_binary_lane: a Foxglove subscription) are bounded per lane instead, each
// lane dropping its own oldest, so one busy subscription never pushes out another's messages.
//
// A WebSocket upgrade may offer subprotocols (Sec-WebSocket-Protocol): the first one offered that
// the handler speaks (ServerHandler::subprotocols) is chosen, echoed in the handshake's answer and
// told to the handler (WsConnection::subprotocol); with none of them the connection is the
// default protocol's, as before.
//
// A request the parser refuses gets 400 (malformed), 431 (header over 8 KiB) or 413 (body over
// 1 MiB) and the connection closes; one that takes longer than request_timeout_s to arrive, or a
// keep-alive connection idle that long, is closed. When accepting fails (no file descriptor
// left), the server tries again shortly instead of giving up.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace skytopia::server::station {

struct HttpRequest {
  std::string method;  ///< "GET", "POST", ...
  std::string target;  ///< path and query, e.g. "/api/episodes?scene=indoor-01"
  std::string body;
  uint64_t connection = 0;  ///< the TCP connection's id, unique among HTTP and WebSocket ones
  std::string token;        ///< from "Authorization: Bearer <token>"; empty without one

  /// The target without its query: "/api/episodes".
  std::string path() const;
  /// The query as a map, "?a=1&b=x" → {a: 1, b: x}; no percent-decoding (the values are ids and
  /// numbers), a key without "=" is dropped.
  std::map<std::string, std::string> query() const;
};

/// A finite number from a query; core::InputError naming `key` when it is missing or not one.
double query_number(const std::map<std::string, std::string>& query, const std::string& key);

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  /// Binary bodies (JPEG frames) use this instead of `body` when set.
  std::shared_ptr<const std::vector<uint8_t>> bytes;
};

/// One WebSocket client. Every method is thread-safe and returns at once. Hold it by weak_ptr
/// (or drop it before the server is destroyed): it lives on the server's I/O context.
class WsConnection {
 public:
  virtual ~WsConnection() = default;
  virtual uint64_t id() const = 0;
  /// `droppable` text (telemetry) is dropped oldest-first beyond max_queued_text waiting.
  virtual void send_text(std::string text, bool droppable = false) = 0;
  virtual void send_binary(std::shared_ptr<const std::vector<uint8_t>> bytes, bool droppable) = 0;
  /// Closes after the queued messages, with `reason` in the close frame.
  virtual void close(std::string reason) = 0;
  /// A binary message in lane `lane`, of which at most `capacity` (0 counts as 1) wait: beyond
  /// that the lane's oldest waiting message is dropped and counted in dropped(). Lanes are apart
  /// from each other and from send_binary's droppable frames.
  virtual void send_binary_lane(std::shared_ptr<const std::vector<uint8_t>> bytes, uint32_t lane,
                                size_t capacity) = 0;
  /// Drops what still waits in lane `lane` (an ended subscription's messages), uncounted; what
  /// is sent to the lane afterwards queues again.
  virtual void discard_lane(uint32_t lane) = 0;
  /// The subprotocol chosen in the handshake; empty for the default protocol.
  virtual const std::string& subprotocol() const = 0;
  /// Binary frames dropped because the client was slow.
  virtual uint64_t dropped() const = 0;
  /// Droppable text messages dropped because the client was slow.
  virtual uint64_t dropped_text() const = 0;
};

class ServerHandler {
 public:
  virtual ~ServerHandler() = default;
  /// Called on a server thread; must not throw for bad input (answer 4xx instead).
  virtual HttpResponse http(const HttpRequest& request) = 0;
  virtual void ws_open(const std::shared_ptr<WsConnection>& c) = 0;
  virtual void ws_text(const std::shared_ptr<WsConnection>& c, std::string_view text) = 0;
  /// A binary message arrived (the protocol has none from clients).
  virtual void ws_binary(const std::shared_ptr<WsConnection>& c, size_t bytes) = 0;
  virtual void ws_close(const std::shared_ptr<WsConnection>& c) = 0;
  /// The WebSocket subprotocols spoken besides the default one, most preferred first.
  virtual std::vector<std::string> subprotocols() const { return {}; }
};

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;  ///< 0: any free port (see HttpServer::port)
  std::string static_dir;
  size_t max_message = 1 << 20;              ///< bytes a client message may have
  size_t max_queued_binary = 4;              ///< droppable binary frames waiting per connection
  size_t max_queued_text = 256;              ///< droppable text messages waiting per connection
  std::vector<std::string> allowed_origins;  ///< besides http://<host>:<port> and localhost
  /// Called on an I/O thread with the Origin of each WebSocket upgrade refused for it, so that
  /// the operator can learn what to allow (a desktop app's, say); unset, nothing is told.
  std::function<void(const std::string& origin)> refused_origin{};
  /// Seconds a client may take to send a whole HTTP request, and keep an idle keep-alive
  /// connection open; then it is closed. Slow clients hold a connection no longer than this.
  int request_timeout_s = 30;
  int threads = 2;
};

class HttpServer {
 public:
  /// Binds at once; throws core::InputError naming "--host"/"--port" when it cannot.
  HttpServer(ServerOptions options, ServerHandler* handler);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// The bound port (the real one when options.port was 0).
  int port() const;
  void start();
  /// Stops accepting, closes every connection and joins the threads. Safe to call twice.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The MIME type served for a file name, by extension.
std::string_view mime_type(std::string_view path);
/// The subprotocol to answer an upgrade that offers `offered` (a Sec-WebSocket-Protocol value,
/// names separated by commas): the first offered that is in `spoken`; empty when none is.
std::string choose_subprotocol(std::string_view offered, const std::vector<std::string>& spoken);
/// True when `origin` may open a WebSocket on a server at `host`:`port`.
bool origin_allowed(std::string_view origin, const std::string& host, int port,
                    const std::vector<std::string>& extra);

}  // namespace skytopia::server::station
