// Soak: one `skytopia serve` process, one operator flying back-to-back flights at 1x and N viewers
// watching every frame (and M Foxglove clients subscribed to every channel), for a while. It prints
// what an operator would want to know after a long shift: whether the control loop held 50 Hz, what
// each viewer lost, whether the server grew, and whether every flight was recorded.
//
//   build/dev/bench/soak_station --seconds 600 --viewers 50     # the campaign
//   build/dev/bench/soak_station --smoke                         # 20 s
//   build/dev/bench/soak_station --seconds 120 --viewers 50 --foxglove 10
//
// The loop's rate is measured at the operator's client from the telemetry of each flight: step k
// should arrive k x 20 ms after step 0; a step more than 20 ms later than that (beyond the
// flight's smallest lag) is a missed deadline. The same is measured at the server from the render
// time that each frame's header carries (every second step), without the delivery to a client
// that shares the cores with the viewers' clients. Viewers' losses are the frames and telemetry a
// flight published (its steps, and steps / frame_every frames) that did not reach them; the
// server drops them on purpose for a client that reads too slowly. RSS and open descriptors are
// the server process's, from /proc. A Foxglove client's losses are the telemetry and camera
// messages the flights published that did not reach it.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <span>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "server/station/frame_message.h"
#include "server/station/scene_assets.h"

namespace {

namespace fs = std::filesystem;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using tcp = net::ip::tcp;

constexpr double kStepMs = 20.0;  // the 50 Hz control period
constexpr const char* kToken = "soak";

struct Server {
  pid_t pid = -1;
  int port = 0;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Starts `skytopia serve` on a free port with its own database and cache; waits for its URL.
Server start_server(const std::string& binary, const fs::path& dir) {
  Server s;
  const fs::path out = dir / "serve.out";
  s.pid = fork();
  if (s.pid == 0) {
    if (!freopen(out.c_str(), "w", stdout) || !freopen((dir / "serve.err").c_str(), "w", stderr))
      _exit(3);
    const std::string db = (dir / "episodes.db").string();
    execl(binary.c_str(), binary.c_str(), "serve", "--port", "0", "--db", db.c_str(), "--token",
          kToken, nullptr);
    _exit(4);
  }
  for (int i = 0; i < 1200 && s.port == 0; ++i) {
    std::smatch m;
    const std::string text = slurp(out);
    if (std::regex_search(text, m, std::regex("http://127\\.0\\.0\\.1:([0-9]+)")))
      s.port = std::stoi(m[1]);
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return s;
}

// A field of /proc/PID/status in kB ("VmRSS").
long proc_kb(pid_t pid, const std::string& field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind(field + ":", 0) == 0) return std::stol(line.substr(field.size() + 1));
  return -1;
}

long open_fds(pid_t pid) {
  long n = 0;
  for ([[maybe_unused]] const auto& e :
       fs::directory_iterator("/proc/" + std::to_string(pid) + "/fd"))
    ++n;
  return n;
}

class Client {
 public:
  // `subprotocol` empty: the browser's protocol.
  explicit Client(int port, const std::string& subprotocol = "") {
    ws_.next_layer().connect(
        {net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
    if (!subprotocol.empty())
      ws_.set_option(websocket::stream_base::decorator([subprotocol](websocket::request_type& r) {
        r.set(beast::http::field::sec_websocket_protocol, subprotocol);
      }));
    ws_.handshake("127.0.0.1", "/ws");
  }
  void send_text(const std::string& text) { ws_.write(net::buffer(text)); }
  void send(const json& j) { ws_.write(net::buffer(j.dump())); }
  // The next message; `binary` says which kind. Throws when the connection ends.
  std::string read(bool* binary) {
    beast::flat_buffer b;
    ws_.read(b);
    *binary = !ws_.got_text();
    return beast::buffers_to_string(b.data());
  }
  void close() {
    beast::error_code ec;
    ws_.close(websocket::close_code::normal, ec);
  }

 private:
  net::io_context ioc_;
  websocket::stream<tcp::socket> ws_{ioc_};
};

// What one viewer saw: per flight id, the telemetry and frames that reached it.
struct Seen {
  std::map<std::string, long> telemetry, frames;
  long errors = 0;
};

void watch(int port, std::atomic<bool>* stop, Seen* seen, std::mutex* m) {
  Client c(port);
  c.send({{"op", "hello"}});
  try {
    for (bool binary = false; !*stop;) {
      const std::string msg = c.read(&binary);
      std::lock_guard<std::mutex> lock(*m);
      if (binary) {
        uint32_t flight = 0;
        if (msg.size() >= 8) std::memcpy(&flight, msg.data() + 4, 4);
        ++seen->frames["f" + std::to_string(flight)];
        continue;
      }
      const json j = json::parse(msg, nullptr, false);
      if (j.value("op", "") == "telemetry") ++seen->telemetry[j["flight"].get<std::string>()];
      if (j.value("op", "") == "error") ++seen->errors;
    }
  } catch (const std::exception&) {  // the server closed it at the end
  }
}

// What one Foxglove client received, per topic, and the statuses it got.
struct FoxgloveSeen {
  std::map<std::string, long> messages;
  long statuses = 0;
};

// A Foxglove client (foxglove.sdk.v1) subscribed to every advertised channel, reading everything.
void watch_foxglove(int port, std::atomic<bool>* stop, std::atomic<int>* ready, FoxgloveSeen* seen,
                    std::mutex* m) {
  Client c(port, "foxglove.sdk.v1");
  std::map<uint32_t, std::string> topic_of;  // subscription id → topic
  try {
    bool binary = false;
    c.read(&binary);  // serverInfo
    const json advertise = json::parse(c.read(&binary));
    json subscriptions = json::array();
    for (const json& ch : advertise["channels"]) {
      const uint32_t id = static_cast<uint32_t>(topic_of.size());
      topic_of[id] = ch["topic"];
      subscriptions.push_back({{"id", id}, {"channelId", ch["id"]}});
    }
    c.send_text(json({{"op", "subscribe"}, {"subscriptions", subscriptions}}).dump());
    ++*ready;
    while (!*stop) {
      const std::string msg = c.read(&binary);
      std::lock_guard<std::mutex> lock(*m);
      if (!binary) {
        ++seen->statuses;
        continue;
      }
      uint32_t sub = 0;
      if (msg.size() >= 5) std::memcpy(&sub, msg.data() + 1, 4);
      ++seen->messages[topic_of.count(sub) ? topic_of[sub] : "?"];
    }
  } catch (const std::exception&) {  // the server closed it at the end
  }
}

// GET of a JSON route with the operator's token.
json get_json(int port, const std::string& target) {
  namespace http = beast::http;
  net::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect({net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
  http::request<http::empty_body> req(http::verb::get, target, 11);
  req.set(http::field::host, "127.0.0.1");
  req.set(http::field::authorization, std::string("Bearer ") + kToken);
  http::write(socket, req);
  beast::flat_buffer b;
  http::response<http::string_body> res;
  http::read(socket, b, res);
  return json::parse(res.body(), nullptr, false);
}

struct Flown {
  std::string id;
  long steps = 0;
  std::vector<double> lateness_ms;  // per step, its lag beyond the flight's smallest
  // Per frame, the same at the server: from the render time in the frame's header, so without
  // the delivery to the operator (which shares these cores with the viewers' clients).
  std::vector<double> server_lateness_ms;
};

// Each value's excess over the smallest of them.
std::vector<double> beyond_smallest(const std::vector<double>& lag) {
  const double best = lag.empty() ? 0 : *std::min_element(lag.begin(), lag.end());
  std::vector<double> out;
  for (double l : lag) out.push_back(l - best);
  return out;
}

// The operator: flies one flight to its end, recording when each step's telemetry arrived.
Flown fly_one(Client& op, const json& goal, int seed, long* errors) {
  op.send({{"op", "fly"},
           {"agent", "expert"},
           {"goal", goal},
           {"start", nullptr},
           {"seed", seed},
           {"speed", 1}});
  Flown f;
  std::vector<double> lag, server_lag;
  for (bool binary = false;;) {
    const std::string msg = op.read(&binary);
    if (binary) {
      const auto h = skytopia::server::station::decode_frame_header(
          std::span(reinterpret_cast<const uint8_t*>(msg.data()), msg.size()));
      if (h && !f.id.empty() && "f" + std::to_string(h->flight) == f.id)
        server_lag.push_back(h->render_time_us / 1000.0 - h->step * kStepMs);
      continue;
    }
    const json j = json::parse(msg, nullptr, false);
    const std::string what = j.value("op", "");
    if (what == "error") {
      ++*errors;
      return f;
    }
    if (what == "flight") f.id = j["flight"];
    if (what == "telemetry" && j["flight"] == f.id) {
      const double now =
          std::chrono::duration<double, std::milli>(Clock::now().time_since_epoch()).count();
      lag.push_back(now - j["step"].get<double>() * kStepMs);
      f.steps = j["step"].get<long>() + 1;
    }
    if (what == "event" && j["flight"] == f.id && j["kind"] != "started") break;
  }
  f.lateness_ms = beyond_smallest(lag);
  f.server_lateness_ms = beyond_smallest(server_lag);
  return f;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Soak the ground station: one operator flying back to back and N viewers"};
  double seconds = 600;
  int viewers = 50;
  int foxglove = 0;
  bool smoke = false;
  std::string binary = SKYTOPIA_BIN;
  app.add_option("--seconds", seconds, "How long the operator keeps flying")
      ->check(CLI::PositiveNumber);
  app.add_option("--viewers", viewers, "Viewer connections watching every frame")
      ->check(CLI::Range(0, 500));
  app.add_option("--foxglove", foxglove,
                 "Foxglove WebSocket clients subscribed to every channel, reading everything")
      ->check(CLI::Range(0, 100));
  app.add_flag("--smoke", smoke, "20 s, for a quick check");
  app.add_option("--binary", binary, "The skytopia binary to serve");
  CLI11_PARSE(app, argc, argv);
  if (smoke) seconds = 20;

  const fs::path dir = fs::temp_directory_path() / ("skytopia-soak-" + std::to_string(getpid()));
  fs::create_directories(dir);
  setenv("SKYTOPIA_CACHE_DIR", (dir / "cache").c_str(), 1);
  const Server server = start_server(binary, dir);
  if (server.port == 0) {
    std::fprintf(stderr, "soak_station: serve did not start: %s\n",
                 slurp(dir / "serve.err").c_str());
    return 1;
  }
  std::vector<json> goals;
  for (const Eigen::Vector2f& c : skytopia::server::station::largest_region_cells(
           get_json(server.port, "/api/scenes/indoor-01/map")))
    goals.push_back({c.x(), c.y(), 1.0});

  std::atomic<bool> stop{false};
  std::mutex seen_lock;
  std::vector<Seen> seen(viewers);
  std::vector<std::thread> watchers;
  for (int i = 0; i < viewers; ++i)
    watchers.emplace_back(watch, server.port, &stop, &seen[i], &seen_lock);
  std::vector<FoxgloveSeen> fox_seen(foxglove);
  std::atomic<int> fox_ready{0};
  for (int i = 0; i < foxglove; ++i)
    watchers.emplace_back(watch_foxglove, server.port, &stop, &fox_ready, &fox_seen[i], &seen_lock);
  for (int i = 0; i < 100 && fox_ready < foxglove; ++i)  // subscribed before the first flight
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  Client op(server.port);
  op.send({{"op", "hello"}, {"token", kToken}});
  std::mt19937 rng(7);
  std::vector<Flown> flights;
  long op_errors = 0;
  // The first flight loads what every later one shares (the renderer, the agent's map): the
  // server's size is taken after it.
  flights.push_back(fly_one(op, goals[rng() % goals.size()], 0, &op_errors));
  const long rss0 = proc_kb(server.pid, "VmRSS"), fds0 = open_fds(server.pid);
  std::vector<long> rss = {rss0};  // after each flight: a plateau, or growth that goes on
  const Clock::time_point end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                   std::chrono::duration<double>(seconds));
  while (Clock::now() < end) {
    flights.push_back(
        fly_one(op, goals[rng() % goals.size()], static_cast<int>(flights.size()), &op_errors));
    rss.push_back(proc_kb(server.pid, "VmRSS"));
    std::printf("\rsoak: %zu flights, %.0f s left   ", flights.size(),
                std::max(0.0, std::chrono::duration<double>(end - Clock::now()).count()));
    std::fflush(stdout);
  }
  std::printf("\n");
  std::this_thread::sleep_for(std::chrono::seconds(1));  // the last frames reach the viewers
  const long rss1 = proc_kb(server.pid, "VmRSS"), fds1 = open_fds(server.pid);
  const json recorded = get_json(server.port, "/api/episodes");
  stop = true;
  op.close();
  kill(server.pid, SIGINT);
  waitpid(server.pid, nullptr, 0);
  for (std::thread& t : watchers) t.join();

  std::vector<double> lateness, server_lateness;
  long steps = 0, missed = 0, server_missed = 0;
  for (const Flown& f : flights) {
    steps += f.steps;
    for (double l : f.lateness_ms) {
      lateness.push_back(l);
      missed += l > kStepMs;
    }
    for (double l : f.server_lateness_ms) {
      server_lateness.push_back(l);
      server_missed += l > kStepMs;
    }
  }
  std::vector<double> lost_frames, lost_telemetry;
  long viewer_errors = 0;
  for (const Seen& s : seen) {
    long frames = 0, telemetry = 0, expected_frames = 0;
    for (const Flown& f : flights) {
      frames += s.frames.count(f.id) ? s.frames.at(f.id) : 0;
      telemetry += s.telemetry.count(f.id) ? s.telemetry.at(f.id) : 0;
      expected_frames += (f.steps + 1) / 2;  // serve's default --frame-every 2
    }
    lost_frames.push_back(expected_frames ? 100.0 * (expected_frames - frames) / expected_frames
                                          : 0);
    lost_telemetry.push_back(steps ? 100.0 * (steps - telemetry) / steps : 0);
    viewer_errors += s.errors;
  }
  std::vector<double> fox_lost_camera, fox_lost_telemetry;
  long fox_statuses = 0;
  long expected_frames = 0;
  for (const Flown& f : flights) expected_frames += (f.steps + 1) / 2;
  for (FoxgloveSeen& s : fox_seen) {
    const auto lost = [](long got, long expected) {
      return expected ? 100.0 * (expected - got) / expected : 0.0;
    };
    fox_lost_camera.push_back(lost(s.messages["/camera"], expected_frames));
    fox_lost_telemetry.push_back(lost(s.messages["/telemetry"], steps));
    fox_statuses += s.statuses;
  }
  long complete = 0;
  for (const json& e : recorded) complete += e.value("state", "") == "complete";
  std::printf("soak_station: %.0f s, %zu flights, %ld steps, 1 operator, %d viewers, %d Foxglove\n",
              seconds, flights.size(), steps, viewers, foxglove);
  std::printf(
      "  control loop (step lateness at the operator): p50 %.1f ms, p99 %.1f ms, max %.1f ms; "
      "%ld of %ld steps past their 20 ms deadline (%.2f %%)\n",
      percentile(lateness, 0.5), percentile(lateness, 0.99), percentile(lateness, 1.0), missed,
      steps, steps ? 100.0 * missed / steps : 0.0);
  const long frames = static_cast<long>(server_lateness.size());
  std::printf(
      "  control loop (step lateness at the server, from frame render times): p50 %.1f ms, p99 "
      "%.1f ms, max %.1f ms; %ld of %ld frames past their 20 ms deadline (%.2f %%)\n",
      percentile(server_lateness, 0.5), percentile(server_lateness, 0.99),
      percentile(server_lateness, 1.0), server_missed, frames,
      frames ? 100.0 * server_missed / frames : 0.0);
  std::printf(
      "  per viewer: frames lost median %.1f %%, max %.1f %%; telemetry lost median %.1f %%, max "
      "%.1f %%\n",
      percentile(lost_frames, 0.5), percentile(lost_frames, 1.0), percentile(lost_telemetry, 0.5),
      percentile(lost_telemetry, 1.0));
  if (foxglove > 0)
    std::printf(
        "  per Foxglove client: camera lost median %.1f %%, max %.1f %%; telemetry lost median "
        "%.1f %%, max %.1f %%\n",
        percentile(fox_lost_camera, 0.5), percentile(fox_lost_camera, 1.0),
        percentile(fox_lost_telemetry, 0.5), percentile(fox_lost_telemetry, 1.0));
  std::printf(
      "  server RSS after the first flight %ld kB, at the end %ld kB (%+.1f %%); open descriptors "
      "%ld -> %ld\n",
      rss0, rss1, rss0 > 0 ? 100.0 * (rss1 - rss0) / rss0 : 0.0, fds0, fds1);
  std::printf("  server RSS after each quarter of the flights:");
  for (int q = 1; q <= 4; ++q) std::printf(" %ld kB", rss[(rss.size() - 1) * q / 4]);
  std::printf("\n");
  std::printf(
      "  errors: operator %ld, viewers %ld, Foxglove statuses %ld; recorded %ld of %zu flights "
      "complete\n",
      op_errors, viewer_errors, fox_statuses, complete, flights.size());
  fs::remove_all(dir);
  const bool ok = op_errors == 0 && viewer_errors == 0 && fox_statuses == 0 &&
                  fox_ready == foxglove && complete == static_cast<long>(flights.size());
  return ok ? 0 : 1;
}
