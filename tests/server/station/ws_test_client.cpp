#include "tests/server/station/ws_test_client.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cerrno>
#include <chrono>
#include <system_error>

namespace skytopia::server::testing {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

std::vector<HttpReply> http_get_all(int port, const std::vector<std::string>& targets,
                                    const std::string& token) {
  net::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect({net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
  beast::flat_buffer buffer;
  std::vector<HttpReply> replies;
  for (const std::string& target : targets) {
    http::request<http::string_body> req(http::verb::get, target, 11);
    req.set(http::field::host, "127.0.0.1");
    req.keep_alive(true);
    if (!token.empty()) req.set(http::field::authorization, "Bearer " + token);
    http::write(socket, req);
    http::response<http::string_body> res;
    http::read(socket, buffer, res);
    replies.push_back({static_cast<int>(res.result_int()),
                       std::string(res[http::field::content_type]), res.body()});
  }
  return replies;
}

HttpReply http_get(int port, const std::string& target, const std::string& token) {
  return http_get_all(port, {target}, token).front();
}

HttpReply http_raw(int port, const std::string& request) {
  net::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect({net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
  net::write(socket, net::buffer(request));
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  beast::error_code ec;
  http::read(socket, buffer, res, ec);
  if (ec) return {};
  return {static_cast<int>(res.result_int()), std::string(res[http::field::content_type]),
          res.body()};
}

namespace {

// A connected TCP socket to 127.0.0.1:port, or -1 with errno set.
int connect_local(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const int e = errno;
    ::close(fd);
    errno = e;
    return -1;
  }
  return fd;
}

}  // namespace

RawConnection::RawConnection(int port) : fd_(connect_local(port)) {
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "connect");
}

std::unique_ptr<RawConnection> RawConnection::open(int port) {
  const int fd = connect_local(port);
  if (fd < 0) return nullptr;
  return std::unique_ptr<RawConnection>(new RawConnection(fd, true));
}

RawConnection::~RawConnection() {
  if (fd_ >= 0) ::close(fd_);
}

bool RawConnection::send(const std::string& bytes) {
  const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
  return n == static_cast<ssize_t>(bytes.size());
}

std::optional<std::string> RawConnection::until_closed(double seconds) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                        std::chrono::duration<double>(seconds));
  std::string got;
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) return std::nullopt;
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left)) <= 0) continue;
    char buffer[4096];
    const ssize_t n = ::recv(p.fd, buffer, sizeof buffer, 0);
    if (n <= 0) return got;  // closed, or reset
    got.append(buffer, static_cast<size_t>(n));
  }
}

struct WsClient::Impl {
  net::io_context ioc;
  websocket::stream<tcp::socket> ws{ioc};
  std::string subprotocol;
};

WsClient::WsClient(int port, const std::string& origin, const std::string& subprotocols)
    : impl_(std::make_unique<Impl>()) {
  auto& ws = impl_->ws;
  ws.next_layer().connect({net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
  ws.set_option(
      websocket::stream_base::decorator([origin, subprotocols](websocket::request_type& r) {
        if (!origin.empty()) r.set(http::field::origin, origin);
        if (!subprotocols.empty()) r.set(http::field::sec_websocket_protocol, subprotocols);
      }));
  websocket::response_type response;
  ws.handshake(response, "127.0.0.1", "/ws");
  impl_->subprotocol = std::string(response[http::field::sec_websocket_protocol]);
}

const std::string& WsClient::subprotocol() const { return impl_->subprotocol; }

WsClient::~WsClient() = default;

void WsClient::send(const std::string& text) {
  impl_->ws.text(true);
  impl_->ws.write(net::buffer(text));
}

void WsClient::send_binary(const std::string& bytes) {
  impl_->ws.binary(true);
  impl_->ws.write(net::buffer(bytes));
}

void WsClient::send_fragments(const std::vector<std::string>& parts) {
  impl_->ws.text(true);
  for (size_t i = 0; i < parts.size(); ++i)
    impl_->ws.write_some(i + 1 == parts.size(), net::buffer(parts[i]));
}

int WsClient::close_code() const { return static_cast<int>(impl_->ws.reason().code); }

std::string WsClient::read(bool* binary) {
  beast::flat_buffer b;
  impl_->ws.read(b);
  if (binary) *binary = !impl_->ws.got_text();
  return beast::buffers_to_string(b.data());
}

}  // namespace skytopia::server::testing
