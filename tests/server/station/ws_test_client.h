// Synchronous HTTP and WebSocket clients for the server tests. Boost.Beast stays in
// ws_test_client.cpp, compiled once, so the tests that use these do not each parse it.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace skytopia::server::testing {

struct HttpReply {
  int status = 0;
  std::string content_type;
  std::string text;
  int result_int() const { return status; }
  const std::string& body() const { return text; }
};

/// GET http://127.0.0.1:port/target, sent as it is (no normalisation), with an optional
/// "Authorization: Bearer <token>".
HttpReply http_get(int port, const std::string& target, const std::string& token = "");

/// GETs each target in turn on one keep-alive connection.
std::vector<HttpReply> http_get_all(int port, const std::vector<std::string>& targets,
                                    const std::string& token = "");

/// Sends `request` byte for byte and reads one response; status 0 when the server closed the
/// connection without one (a request its parser refused).
HttpReply http_raw(int port, const std::string& request);

/// A raw TCP connection, for clients that misbehave: half a request and then silence, or
/// bytes no HTTP client would send. Plain POSIX sockets, so that it works with no descriptor to
/// spare.
class RawConnection {
 public:
  /// Connects to 127.0.0.1:port; throws std::system_error when it cannot.
  explicit RawConnection(int port);
  /// The same, but nullptr when it cannot connect (no descriptor left, say), without throwing.
  static std::unique_ptr<RawConnection> open(int port);
  ~RawConnection();
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;
  /// Sends the bytes as they are; false when the server has closed the connection.
  bool send(const std::string& bytes);
  /// Everything the server sends until it closes the connection; nullopt when it has not closed
  /// it within `seconds`.
  std::optional<std::string> until_closed(double seconds);

 private:
  explicit RawConnection(int fd, bool) : fd_(fd) {}
  int fd_ = -1;
};

/// A connected WebSocket client; `origin` empty sends none, as non-browser clients do.
/// `subprotocols` (names separated by commas) goes in Sec-WebSocket-Protocol when not empty.
class WsClient {
 public:
  explicit WsClient(int port, const std::string& origin = "", const std::string& subprotocols = "");
  /// The server's Sec-WebSocket-Protocol answer; empty when it chose none.
  const std::string& subprotocol() const;
  ~WsClient();
  void send(const std::string& text);
  void send_binary(const std::string& bytes);
  /// One text message sent as a frame per part (a fragmented message).
  void send_fragments(const std::vector<std::string>& parts);
  /// The next message; `binary` tells which kind it was.
  std::string read(bool* binary = nullptr);
  /// The code of the server's close frame, once read() has thrown on it (0 before).
  int close_code() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skytopia::server::testing
