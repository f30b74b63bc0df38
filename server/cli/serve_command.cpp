#include <signal.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/scene/catalogue.h"
#include "server/agents/agents.h"
#include "server/cli/commands.h"
#include "server/dds/messages.h"
#include "server/mcap/episode_mcap.h"
#include "server/station/dds_bridge.h"
#include "server/station/episode_store.h"
#include "server/station/ground_station.h"
#include "server/station/http_server.h"
#include "server/station/protocol_constants.h"

namespace skytopia::server::cli {

namespace {

namespace fs = std::filesystem;

struct ServeArgs {
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string scene = "indoor-01";
  std::string agent = agents::default_agent();
  std::string db;
  std::string renderer = "auto";
  std::string token;
  std::string token_file;
  std::string web = SKYTOPIA_WEB_DIR;
  int frame_every = 2;
  int jpeg_quality = 80;
  bool dds = false;
  int domain = 0;
  std::string vehicle;
  std::vector<std::string> allowed_origins;
};

// Tells the operator once per origin (up to a few dozen) that a WebSocket from it was refused and
// how to let it in: a desktop app's origin (Foxglove's, say) is not known in advance.
class OriginsTold {
 public:
  void tell(const std::string& origin) {
    constexpr size_t kMaxTold = 32;
    std::lock_guard<std::mutex> lock(mutex_);
    if (told_.size() >= kMaxTold || !told_.insert(origin).second) return;
    std::fprintf(stderr,
                 "skytopia serve: refused a WebSocket from origin %s (serve --allow-origin %s "
                 "lets its pages connect)\n",
                 origin.c_str(), origin.c_str());
  }

 private:
  std::mutex mutex_;
  std::set<std::string> told_;
};

std::string default_db() {
  const char* data = std::getenv("XDG_DATA_HOME");
  const char* home = std::getenv("HOME");
  const fs::path base = data && *data   ? fs::path(data)
                        : home && *home ? fs::path(home) / ".local" / "share"
                                        : fs::temp_directory_path();
  return (base / "skytopia" / "episodes.db").string();
}

std::string random_token() {
  std::random_device rd;
  char buf[33];
  for (int i = 0; i < 4; ++i) std::snprintf(buf + 8 * i, 9, "%08x", rd());
  return buf;
}

// The token goes into the operator URL, so it must need no escaping there.
void check_token(const std::string& token, const std::string& input) {
  const bool url_safe = std::all_of(token.begin(), token.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~';
  });
  if (token.empty() || !url_safe)
    throw core::InputError(input, "the token must be letters, digits, '-', '_', '.' or '~'");
}

// The first line of the file, without its line end; given this way the token stays out of `ps`.
std::string read_token_file(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line))
    throw core::InputError("--token-file", "cannot read a token from '" + path + "'");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  check_token(line, "--token-file");
  return line;
}

// The operator token: --token, the first line of --token-file, or a random one.
std::string operator_token(const ServeArgs& a) {
  if (!a.token_file.empty()) return read_token_file(a.token_file);
  if (a.token.empty()) return random_token();
  check_token(a.token, "--token");
  return a.token;
}

void run_serve(ServeArgs a) {
  agents::check_agent_name(a.agent);
  if (!a.vehicle.empty()) dds::parse_vehicle(a.vehicle, "--vehicle");
  if (!scene::find_scene(a.scene))
    throw core::InputError("--scene", "'" + a.scene + "' is not a catalogue scene");
  a.token = operator_token(a);
  if (a.db.empty()) a.db = default_db();
  fs::create_directories(fs::path(a.db).parent_path());

  // Ctrl-C and SIGTERM are taken by sigwait below, so every thread started from here on has
  // them blocked and the shutdown runs on this thread, in order.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  station::EpisodeStore store(a.db);
  station::StationOptions so;
  so.agents = agents::roster();
  so.token = a.token;
  so.version = SKYTOPIA_VERSION;
  so.renderer = a.renderer;
  so.default_scene = a.scene;
  so.default_agent = a.agent;
  so.frame_every = a.frame_every;
  so.jpeg_quality = a.jpeg_quality;
  if (!a.vehicle.empty()) so.vehicle = dds::parse_vehicle(a.vehicle, "--vehicle");
  so.dds_domain = a.domain;
  so.episode_mcap = [](const station::EpisodeStore& store, int64_t id) {
    return mcap::recording_bytes(store, mcap::episode_recording(store, id));
  };
  auto station = std::make_unique<station::GroundStation>(so, &store);
  std::unique_ptr<station::DdsBridge> bridge;
  if (a.dds)
    bridge =
        std::make_unique<station::DdsBridge>(*station, station::BridgeOptions{.domain = a.domain});
  station::ServerOptions ho;
  ho.host = a.host;
  ho.port = a.port;
  ho.static_dir = a.web;
  ho.max_message = protocol::kMaxMessageBytes;
  ho.allowed_origins = a.allowed_origins;
  ho.refused_origin = [told = std::make_shared<OriginsTold>()](const std::string& origin) {
    told->tell(origin);
  };
  auto http = std::make_unique<station::HttpServer>(ho, station.get());
  http->start();
  std::printf("skytopia serve: http://%s:%d  (default scene %s, agent %s)\n", a.host.c_str(),
              http->port(), a.scene.c_str(), a.agent.c_str());
  if (a.token_file.empty()) {
    std::printf("operator token: %s\n", a.token.c_str());
    std::printf("open as operator: http://%s:%d/?token=%s\n", a.host.c_str(), http->port(),
                a.token.c_str());
  } else {  // a token given in a file is not printed either
    std::printf("operator token: the first line of %s (open http://%s:%d/?token=...)\n",
                a.token_file.c_str(), a.host.c_str(), http->port());
  }
  std::printf("Foxglove / Lichtblick (live, watch only): ws://%s:%d/ws\n", a.host.c_str(),
              http->port());
  std::printf("episodes: %s%s\n", a.db.c_str(),
              store.recovered_incomplete() ? (" (" + std::to_string(store.recovered_incomplete()) +
                                              " interrupted flight(s) marked incomplete)")
                                                 .c_str()
                                           : "");
  if (bridge)
    std::printf("DDS: domain %d, topics rt/skytopia/... (goals in on rt/skytopia/fly_to)\n",
                a.domain);
  if (!so.vehicle.empty())
    std::printf("vehicle: %s over DDS domain %d\n", so.vehicle.c_str(), a.domain);
  if (!fs::is_regular_file(fs::path(a.web) / "index.html"))
    std::printf("web client not built (%s/index.html missing): the API and WebSocket work\n",
                a.web.c_str());
  std::fflush(stdout);
  int sig = 0;
  sigwait(&signals, &sig);
  std::printf("skytopia serve: %s, shutting down\n", sig == SIGINT ? "interrupted" : "terminated");
  // In this order: no more client messages, then flights stopped and the recorder drained (the
  // station lets go of every connection), then the connections' I/O context goes.
  http->stop();
  bridge.reset();
  station.reset();
  http.reset();
}

}  // namespace

void add_serve_command(CLI::App& app) {
  static ServeArgs sa;
  CLI::App* s = app.add_subcommand("serve", "Run the ground station: HTTP, WebSocket, recorder");
  s->add_option("--host", sa.host, "Address to bind (127.0.0.1: this machine only)")
      ->capture_default_str();
  s->add_option("--port", sa.port, "TCP port (0: any free one)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  s->add_option("--scene", sa.scene, "Default scene offered to the browser")->capture_default_str();
  s->add_option("--agent", sa.agent, "Default agent")->capture_default_str();
  s->add_option("--db", sa.db, "Episode database (default ~/.local/share/skytopia/episodes.db)");
  s->add_option("--renderer", sa.renderer, "auto, cpu or gl")->capture_default_str();
  CLI::Option* token =
      s->add_option("--token", sa.token, "Operator token (default: a random one, printed)");
  s->add_option("--token-file", sa.token_file,
                "Read the operator token from the first line of this file (out of `ps`)")
      ->excludes(token);
  s->add_option("--web", sa.web, "Folder of the built web client")->capture_default_str();
  s->add_option("--frame-every", sa.frame_every,
                "Control steps (50 Hz) per streamed frame: 2 gives 25 fps at 1x")
      ->check(CLI::Range(1, 50))
      ->capture_default_str();
  s->add_option("--jpeg-quality", sa.jpeg_quality, "Quality of the streamed and recorded frames")
      ->check(CLI::Range(10, 100))
      ->capture_default_str();
  s->add_option("--allow-origin", sa.allowed_origins,
                "A web origin besides the server's own whose pages may open the WebSocket, e.g. "
                "https://app.foxglove.dev for Foxglove in a browser (repeatable)");
  s->add_flag("--dds", sa.dds,
              "Publish the streams on DDS (rt/skytopia/...) for ROS 2 tools, and take goals on "
              "rt/skytopia/fly_to");
  s->add_option("--vehicle", sa.vehicle,
                "dds:NAME: fly the vehicle of `skytopia sim-node --name NAME` instead of a local "
                "simulation");
  s->add_option("--domain", sa.domain, "DDS domain id (with --dds or --vehicle)")
      ->check(CLI::Range(0, 230))
      ->capture_default_str();
  s->callback([] { run_serve(sa); });
}

}  // namespace skytopia::server::cli
