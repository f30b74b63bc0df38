#include "server/station/http_server.h"

#include <algorithm>
#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "engine/core/error.h"
#include "server/station/static_files.h"

namespace skytopia::server::station {

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

// Over this multiple of max_message a message is not even buffered: the connection closes.
constexpr size_t kHardLimitFactor = 4;
constexpr size_t kMaxRequestBody = 1 << 20;
constexpr size_t kMaxRequestHeader = 8192;  // Beast's default, stated so errors can name it
// After a failed accept (out of file descriptors, say), the next try waits this long.
constexpr auto kAcceptRetry = std::chrono::milliseconds(100);

std::string error_json(std::string_view message) {
  std::string escaped;
  for (char c : message) {
    if (c == '"' || c == '\\') escaped += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) escaped += c;
  }
  return R"({"op":"error","message":")" + escaped + "\"}";
}

std::string_view authorization(const http::request<http::string_body>& req) {
  const auto value = req[http::field::authorization];
  return {value.data(), value.size()};
}

// The operator token of an "Authorization: Bearer <token>" header; empty without one.
std::string bearer_token(std::string_view authorization) {
  constexpr std::string_view kScheme = "Bearer ";
  if (authorization.substr(0, kScheme.size()) != kScheme) return "";
  return std::string(authorization.substr(kScheme.size()));
}

class WsSession : public WsConnection, public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, const ServerOptions& options, ServerHandler* handler, uint64_t id)
      : ws_(std::move(socket)), options_(options), handler_(handler), id_(id) {}

  void accept(http::request<http::string_body> request) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    subprotocol_ = choose_subprotocol(std::string(request[http::field::sec_websocket_protocol]),
                                      handler_->subprotocols());
    if (!subprotocol_.empty())
      ws_.set_option(websocket::stream_base::decorator(
          [protocol = subprotocol_](websocket::response_type& response) {
            response.set(http::field::sec_websocket_protocol, protocol);
          }));
    ws_.read_message_max(options_.max_message * kHardLimitFactor);
    // The request must outlive the asynchronous accept, so the session keeps it.
    request_ = std::move(request);
    ws_.async_accept(request_, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->open_ = true;
      self->handler_->ws_open(self);
      self->read();
    });
  }

  uint64_t id() const override { return id_; }
  const std::string& subprotocol() const override { return subprotocol_; }
  uint64_t dropped() const override { return dropped_.load(); }
  uint64_t dropped_text() const override { return dropped_text_.load(); }

  void send_text(std::string text, bool droppable) override {
    net::post(
        ws_.get_executor(), [self = shared_from_this(), t = std::move(text), droppable]() mutable {
          if (self->finished_) return;
          self->queue_.push_back({std::make_shared<std::string>(std::move(t)), nullptr, droppable});
          self->drop_excess();
          self->write();
        });
  }

  void send_binary(std::shared_ptr<const std::vector<uint8_t>> bytes, bool droppable) override {
    net::post(ws_.get_executor(), [self = shared_from_this(), b = std::move(bytes), droppable] {
      if (self->finished_) return;
      self->queue_.push_back({nullptr, b, droppable});
      self->drop_excess();
      self->write();
    });
  }

  void send_binary_lane(std::shared_ptr<const std::vector<uint8_t>> bytes, uint32_t lane,
                        size_t capacity) override {
    net::post(ws_.get_executor(), [self = shared_from_this(), b = std::move(bytes), lane,
                                   capacity = std::max<size_t>(capacity, 1)] {
      if (self->finished_) return;
      self->queue_.push_back({nullptr, b, true, lane, capacity});
      self->drop_excess();
      self->write();
    });
  }

  void discard_lane(uint32_t lane) override {
    net::post(ws_.get_executor(), [self = shared_from_this(), lane] {
      std::erase_if(self->queue_,
                    [lane](const Outgoing& o) { return o.lane_capacity && o.lane == lane; });
    });
  }

  void close(std::string reason) override {
    net::post(ws_.get_executor(), [self = shared_from_this(), r = std::move(reason)] {
      self->close_reason_ = r;
      self->closing_ = true;
      self->write();
    });
  }

 private:
  struct Outgoing {
    std::shared_ptr<std::string> text;
    std::shared_ptr<const std::vector<uint8_t>> binary;
    bool droppable;
    uint32_t lane = 0;
    size_t lane_capacity = 0;  // 0: in no lane
  };

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, size_t bytes) {
      if (ec) return self->finish();
      const bool text = self->ws_.got_text();
      if (bytes > self->options_.max_message) {
        self->send_text(error_json("message of " + std::to_string(bytes) + " bytes is over the " +
                                   std::to_string(self->options_.max_message) + "-byte limit"),
                        false);
      } else if (text) {
        const std::string s = beast::buffers_to_string(self->buffer_.data());
        self->handler_->ws_text(self, s);
      } else {
        self->handler_->ws_binary(self, bytes);
      }
      self->buffer_.consume(self->buffer_.size());
      self->read();
    });
  }

  // Keeps at most max_queued_binary droppable frames and max_queued_text droppable texts waiting,
  // and each lane's capacity of its own messages, dropping the oldest (never the message being
  // written, which has left the queue).
  void drop_excess() {
    size_t binary = 0, text = 0;
    std::map<uint32_t, size_t> in_lane;  // stays empty, and unallocated, without lanes
    for (const Outgoing& o : queue_) {
      if (o.lane_capacity)
        ++in_lane[o.lane];
      else if (o.droppable)
        ++(o.binary ? binary : text);
    }
    for (auto it = queue_.begin(); it != queue_.end();) {
      size_t* count = it->lane_capacity ? &in_lane[it->lane] : it->binary ? &binary : &text;
      const size_t limit = it->lane_capacity ? it->lane_capacity
                           : it->binary      ? options_.max_queued_binary
                                             : options_.max_queued_text;
      if (it->droppable && *count > limit) {
        --*count;
        ++(it->binary ? dropped_ : dropped_text_);
        it = queue_.erase(it);
      } else {
        ++it;
      }
    }
  }

  void write() {
    if (writing_ || !open_) return;
    if (queue_.empty()) {
      if (closing_ && !closed_) {
        closed_ = true;
        ws_.async_close(websocket::close_reason(websocket::close_code::normal, close_reason_),
                        [self = shared_from_this()](beast::error_code) {});
      }
      return;
    }
    writing_ = true;
    current_ = std::move(queue_.front());
    queue_.pop_front();
    const auto done = [self = shared_from_this()](beast::error_code ec, size_t) {
      self->writing_ = false;
      if (ec) return self->finish();
      self->write();
    };
    if (current_.text) {
      ws_.text(true);
      ws_.async_write(net::buffer(*current_.text), done);
    } else {
      ws_.binary(true);
      ws_.async_write(net::buffer(*current_.binary), done);
    }
  }

  void finish() {
    if (finished_) return;
    finished_ = true;
    queue_.clear();
    if (open_) handler_->ws_close(shared_from_this());
    open_ = false;
  }

  websocket::stream<beast::tcp_stream> ws_;
  http::request<http::string_body> request_;
  const ServerOptions& options_;
  ServerHandler* handler_;
  uint64_t id_;
  beast::flat_buffer buffer_;
  std::deque<Outgoing> queue_;
  Outgoing current_;
  std::atomic<uint64_t> dropped_{0}, dropped_text_{0};
  bool open_ = false, writing_ = false, closing_ = false, closed_ = false, finished_ = false;
  std::string close_reason_;
  std::string subprotocol_;
};

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, const ServerOptions& options, ServerHandler* handler,
              std::atomic<uint64_t>* ids, int port)
      : stream_(std::move(socket)),
        options_(options),
        handler_(handler),
        ids_(ids),
        port_(port),
        id_(++*ids) {}

  void read() {
    parser_.emplace();
    parser_->body_limit(kMaxRequestBody);
    parser_->header_limit(kMaxRequestHeader);
    stream_.expires_after(std::chrono::seconds(options_.request_timeout_s));
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, size_t) {
                       if (ec) return self->refuse(ec);
                       self->handle(self->parser_->release());
                     });
  }

 private:
  // A request the parser refused gets one status that says why, and the connection closes. A
  // client that left, or sent nothing for request_timeout_s, is only closed.
  void refuse(beast::error_code ec) {
    if (ec.category() != http::make_error_code(http::error::end_of_stream).category() ||
        ec == http::error::end_of_stream || ec == http::error::partial_message)
      return shut();
    http::request<http::string_body> req;
    req.keep_alive(false);
    if (ec == http::error::header_limit)
      return reply(req, 431, "text/plain",
                   "request header over " + std::to_string(kMaxRequestHeader) + " bytes");
    if (ec == http::error::body_limit)
      return reply(req, 413, "text/plain",
                   "request body over " + std::to_string(kMaxRequestBody) + " bytes");
    reply(req, 400, "text/plain", "malformed request: " + ec.message());
  }

  void handle(http::request<http::string_body> req) {
    if (websocket::is_upgrade(req)) {
      const std::string origin(req[http::field::origin]);
      if (req.target() != "/ws") return reply(req, 404, "text/plain", "no WebSocket here");
      if (!origin.empty() &&
          !origin_allowed(origin, options_.host, port_, options_.allowed_origins)) {
        if (options_.refused_origin) options_.refused_origin(origin);
        return reply(req, 403, "text/plain", "origin " + origin + " may not connect");
      }
      stream_.expires_never();
      std::make_shared<WsSession>(stream_.release_socket(), options_, handler_, ++*ids_)
          ->accept(std::move(req));
      return;
    }
    const std::string target(req.target());
    if (target.rfind("/api/", 0) == 0) {
      HttpRequest r{std::string(req.method_string()), target, req.body(), id_,
                    bearer_token(authorization(req))};
      HttpResponse out;
      try {
        out = handler_->http(r);
      } catch (const std::exception& e) {
        out = {500, "application/json", error_json(e.what()), nullptr};
      }
      if (out.bytes) return reply_bytes(req, out.status, out.content_type, out.bytes);
      return reply(req, out.status, out.content_type, std::move(out.body));
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head)
      return reply(req, 405, "text/plain", "only GET for files");
    const std::optional<std::string> path = static_file(options_.static_dir, target);
    if (!path) return reply(req, 404, "text/plain", "not found");
    std::ifstream in(*path, std::ios::binary);
    std::stringstream body;
    body << in.rdbuf();
    reply(req, 200, std::string(mime_type(*path)), body.str());
  }

  void reply(const http::request<http::string_body>& req, int status, const std::string& type,
             std::string body) {
    auto res = std::make_shared<http::response<http::string_body>>(
        static_cast<http::status>(status), req.version());
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-store");
    res->keep_alive(req.keep_alive());
    res->body() = std::move(body);
    res->prepare_payload();
    if (req.method() == http::verb::head) {  // the length the GET would have, and no body
      const size_t length = res->body().size();
      res->body().clear();
      res->content_length(length);
    }
    stream_.expires_after(std::chrono::seconds(options_.request_timeout_s));  // a slow reader too
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res](beast::error_code ec, size_t) {
                        if (ec || !res->keep_alive()) return self->shut();
                        self->read();
                      });
  }

  void reply_bytes(const http::request<http::string_body>& req, int status, const std::string& type,
                   const std::shared_ptr<const std::vector<uint8_t>>& b) {
    std::string body(b->begin(), b->end());
    reply(req, status, type, std::move(body));
  }

  void shut() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  const ServerOptions& options_;
  ServerHandler* handler_;
  std::atomic<uint64_t>* ids_;
  int port_;
  uint64_t id_;  // this connection's, as HttpRequest::connection
};

}  // namespace

std::string HttpRequest::path() const { return target.substr(0, target.find('?')); }

std::map<std::string, std::string> HttpRequest::query() const {
  std::map<std::string, std::string> out;
  const size_t q = target.find('?');
  if (q == std::string::npos) return out;
  std::stringstream ss(target.substr(q + 1));
  for (std::string kv; std::getline(ss, kv, '&');) {
    const size_t eq = kv.find('=');
    if (eq != std::string::npos) out[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  return out;
}

double query_number(const std::map<std::string, std::string>& query, const std::string& key) {
  const auto it = query.find(key);
  if (it == query.end()) throw core::InputError(key, "missing");
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (it->second.empty() || *end || !std::isfinite(v))
    throw core::InputError(key, "'" + it->second + "' is not a finite number");
  return v;
}

std::string_view mime_type(std::string_view path) {
  const auto ends = [&](std::string_view ext) {
    return path.size() >= ext.size() && path.substr(path.size() - ext.size()) == ext;
  };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js") || ends(".mjs")) return "text/javascript";
  if (ends(".css")) return "text/css";
  if (ends(".json")) return "application/json";
  if (ends(".png")) return "image/png";
  if (ends(".jpg") || ends(".jpeg")) return "image/jpeg";
  if (ends(".svg")) return "image/svg+xml";
  if (ends(".wasm")) return "application/wasm";
  return "application/octet-stream";
}

std::string choose_subprotocol(std::string_view offered, const std::vector<std::string>& spoken) {
  while (!offered.empty()) {
    const size_t comma = offered.find(',');
    std::string_view name = offered.substr(0, comma);
    offered = comma == std::string_view::npos ? std::string_view() : offered.substr(comma + 1);
    while (!name.empty() && (name.front() == ' ' || name.front() == '\t')) name.remove_prefix(1);
    while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.remove_suffix(1);
    for (const std::string& s : spoken)
      if (!name.empty() && name == s) return s;
  }
  return "";
}

bool origin_allowed(std::string_view origin, const std::string& host, int port,
                    const std::vector<std::string>& extra) {
  const std::string p = ":" + std::to_string(port);
  for (const std::string& h : {host, std::string("127.0.0.1"), std::string("localhost")})
    if (origin == "http://" + h + p) return true;
  for (const std::string& o : extra)
    if (origin == o) return true;
  return false;
}

struct HttpServer::Impl {
  ServerOptions options;
  ServerHandler* handler;
  net::io_context ioc;
  tcp::acceptor acceptor{ioc};
  std::vector<std::thread> threads;
  std::atomic<uint64_t> ids{0};
  int port = 0;
  bool running = false;

  net::steady_timer retry{ioc};

  void accept() {
    acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket s) {
      if (ec == net::error::operation_aborted) return;  // the acceptor was closed
      if (ec) {  // out of file descriptors, say: a client closing frees one, so try again
        retry.expires_after(kAcceptRetry);
        return retry.async_wait([this](beast::error_code e) {
          if (!e) accept();
        });
      }
      // Frames and telemetry are small writes that must leave at once: without this, Nagle's
      // algorithm holds one back until the previous one is acknowledged.
      beast::error_code ignored;
      s.set_option(tcp::no_delay(true), ignored);
      std::make_shared<HttpSession>(std::move(s), options, handler, &ids, port)->read();
      accept();
    });
  }
};

HttpServer::HttpServer(ServerOptions options, ServerHandler* handler)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->handler = handler;
  beast::error_code ec;
  const net::ip::address address = net::ip::make_address(impl_->options.host, ec);
  if (ec) throw core::InputError("--host", "'" + impl_->options.host + "' is not an IP address");
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(impl_->options.port));
  tcp::acceptor& a = impl_->acceptor;
  a.open(endpoint.protocol(), ec);
  if (!ec) a.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(endpoint, ec);
  if (!ec) a.listen(net::socket_base::max_listen_connections, ec);
  if (ec)
    throw core::InputError("--port", "cannot listen on " + impl_->options.host + ":" +
                                         std::to_string(impl_->options.port) + ": " + ec.message());
  impl_->port = a.local_endpoint().port();
}

HttpServer::~HttpServer() { stop(); }

int HttpServer::port() const { return impl_->port; }

void HttpServer::start() {
  if (impl_->running) return;
  impl_->running = true;
  impl_->accept();
  for (int i = 0; i < std::max(1, impl_->options.threads); ++i)
    impl_->threads.emplace_back([this] { impl_->ioc.run(); });
}

void HttpServer::stop() {
  if (!impl_->running) return;
  impl_->running = false;
  net::post(impl_->ioc, [this] {
    beast::error_code ec;
    impl_->acceptor.close(ec);
  });
  impl_->ioc.stop();
  for (std::thread& t : impl_->threads) t.join();
  impl_->threads.clear();
}

}  // namespace skytopia::server::station
