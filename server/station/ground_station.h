// The ground station: flights on demand, streamed to every browser and recorded.
//
//   station::EpisodeStore store(db_path);
//   station::GroundStation station({.token = token}, &store);
//   station::HttpServer http({.port = 8080, .static_dir = "web/dist"}, &station);
//   http.start();
//   std::string id = station.fly(request);   // or a browser's {"op":"fly", ...}
//   http.stop();  // then destroy the station, then the server: connections live on its I/O
//
// Each flight runs an eval::EpisodeRunner on its own thread, paced to `speed` times real time
// (0: as fast as possible), and publishes telemetry (every 50 Hz step), JPEG frames (every
// frame_every steps), the planned path and start/end events on the TopicBus. Two consumers take
// them from there: the recorder (into the EpisodeStore) and the fan-out to WebSocket clients,
// where telemetry and frames are droppable, so a slow browser loses them and nothing else.
//
// A comparison flies one episode with several agents, one after another, and records them as a
// group that /api/comparisons lists.
//
// The WebSocket protocol (JSON text; server/PROTOCOL.md has every field):
//   client: hello{token?} fly{scene, agent, mode, goal, goal_yaw?, start?, start_yaw?, seed?,
//           speed?} compare{...fly, agents | from, agents} stop{flight} speed{flight, speed}
//           take_control ping
//   server: welcome{role, connection, control} control{holder} flight{flight} comparison{
//           comparison, flights} telemetry path event{kind} error{message} pong, and binary
//           frames (server/frame_message.h).
// One operator connection at a time is in control: the first to fly while nobody holds it takes
// it, take_control takes it over, and closing gives it back; every client hears each change
// (control{holder}). Only the holder may fly, compare or change a speed; every operator connection
// may stop a flight. Any number of viewers watch; control (fly, stop, speed) needs the operator
// token, and so does generating a scene that is not in the cache (an HTTP request proves it with
// "Authorization: Bearer <token>"). Goal-view renders are rate-limited per connection, and for all
// viewers together. Every bad message gets an error to its sender only, and the station carries on.
// A WebSocket on /ws that asks for a Foxglove subprotocol (foxglove.sdk.v1 or
// foxglove.websocket.v1) speaks the Foxglove WebSocket protocol instead (foxglove_live.h): it
// watches the live flights on the channels of a recording's MCAP file, and controls nothing.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "engine/eval/agent_roster.h"
#include "engine/eval/episode.h"
#include "engine/nav/scene_cache.h"
#include "engine/scene/catalogue.h"
#include "server/station/episode_store.h"
#include "server/station/flight_request.h"
#include "server/station/foxglove_live.h"
#include "server/station/http_server.h"
#include "server/station/rate_limiter.h"
#include "server/station/topic_bus.h"

namespace skytopia::server::dds {
class Participant;
}

namespace skytopia::server::station {

struct StationOptions {
  std::string token;                        ///< the operator token; empty: nobody may control
  std::string version;                      ///< the build's, for /api/config
  std::string default_scene = "indoor-01";  ///< what the browser offers first (/api/config)
  eval::AgentRoster agents;                 ///< what flights may fly (serve: server/agents' roster)
  std::string default_agent = "expert";
  std::string renderer = "auto";
  int render_threads = 0;
  int frame_every = 2;  ///< control steps per streamed frame: 25 fps at 1x
  int jpeg_quality = 80;
  /// Fly this DDS vehicle (a sim-node's --name) instead of simulating one: one flight at a time.
  std::string vehicle;
  int dds_domain = 0;
  /// Goal-view renders one HTTP connection may ask for at once, and then per second. Viewers (no
  /// operator token) share one such allowance besides, so new connections do not add to it.
  double view_burst = 8;
  double views_per_second = 2;
  /// A recorded episode as an MCAP file, for GET /api/episodes/ID/mcap (serve hands it
  /// server/mcap's export, so the station links no MCAP code); unset, that route answers 404.
  std::function<std::vector<uint8_t>(const EpisodeStore& store, int64_t episode)> episode_mcap{};
};

struct Comparison {
  std::string id;  ///< "c<N>", unique in the episode store
  std::vector<std::pair<std::string, std::string>> flights;  ///< (agent, flight id)
};

class GroundStation : public ServerHandler {
 public:
  /// `store` may be null (nothing is recorded).
  GroundStation(StationOptions options, EpisodeStore* store);
  /// Stops every flight and joins the threads.
  ~GroundStation() override;

  TopicBus& bus() { return bus_; }
  const StationOptions& options() const { return options_; }
  /// Checks the request (scene, agent, mode, goal inside the bounds, in free space and reachable)
  /// and starts the flight. Throws core::InputError naming the field that is wrong.
  std::string fly(const FlightRequest& request);
  /// Checks the request as fly() does (or finds the recorded episode `from`) and queues one
  /// flight per agent on the same episode, with the same seed.
  Comparison compare(const CompareRequest& request);
  /// Asks a flight to stop; false if there is no such flight running.
  bool stop(const std::string& flight);
  bool set_speed(const std::string& flight, double speed);
  /// Blocks until no flight is running and the recorder has written everything published.
  void wait_idle();
  /// Flights the station still holds: running, or ended and not yet reaped (each launch reaps
  /// the ended ones and joins their threads, so this stays small however long serve runs).
  size_t flights_held();

  HttpResponse http(const HttpRequest& request) override;
  void ws_open(const std::shared_ptr<WsConnection>& c) override;
  void ws_text(const std::shared_ptr<WsConnection>& c, std::string_view text) override;
  void ws_binary(const std::shared_ptr<WsConnection>& c, size_t bytes) override;
  void ws_close(const std::shared_ptr<WsConnection>& c) override;
  /// Foxglove's (foxglove_live.h): a WebSocket that asks for either speaks that protocol.
  std::vector<std::string> subprotocols() const override;

 private:
  struct SceneViews;
  struct Flight;
  struct Client {
    std::weak_ptr<WsConnection> connection;
    bool operator_role = false;
  };

  /// A catalogue scene; throws core::InputError naming the field "scene" for any other.
  std::shared_ptr<nav::CachedScene> scene(const std::string& id);
  SceneViews& views(const std::string& id);
  /// What a Foxglove client's /map and /points show of a catalogue scene.
  std::optional<SceneLayers> layers(const std::string& id);
  eval::Episode plan(const FlightRequest& request, nav::CachedScene& scene) const;
  /// Registers one flight per agent and starts one thread that flies them in order.
  std::vector<std::shared_ptr<Flight>> launch(std::shared_ptr<nav::CachedScene> scene,
                                              const eval::Episode& episode,
                                              const FlightRequest& request,
                                              const std::vector<std::string>& agents,
                                              const std::string& comparison);
  void run_flight(std::shared_ptr<Flight> flight);
  /// The recorder could not store a flight's data (a full disk): the flight is stopped and ends
  /// with an error that gives `why`.
  void recording_failed(const std::string& flight, const std::string& why);
  /// Drops the ended flights and joins their threads; a comparison's once all its runs ended.
  void reap();
  // The REST routes of http() (ground_station_http.cpp); `rest` is the path after a route that
  // ends in '/', empty for the others.
  HttpResponse config_route(const std::string& rest, const HttpRequest& request);
  HttpResponse agents_route(const std::string& rest, const HttpRequest& request);
  HttpResponse scenes_route(const std::string& rest, const HttpRequest& request);
  HttpResponse scene_route(const std::string& rest, const HttpRequest& request);
  HttpResponse comparisons_route(const std::string& rest, const HttpRequest& request);
  HttpResponse comparison_route(const std::string& rest, const HttpRequest& request);
  HttpResponse episodes_route(const std::string& rest, const HttpRequest& request);
  HttpResponse episode_route(const std::string& rest, const HttpRequest& request);
  bool is_operator(const std::string& token) const;
  /// Takes a goal view from the connection's bucket and, for a viewer, from all viewers' one.
  bool view_allowed(const HttpRequest& request);
  /// True when the scene is loaded or in the cache: when using it generates nothing.
  bool ready(const scene::CatalogueEntry& entry);
  void publish(Message m);  // counted, so wait_idle knows when the recorder has caught up
  void record();
  void fan_out();
  // The WebSocket side (ground_station_ws.cpp): a client's message and its answer.
  std::string handle(const std::shared_ptr<WsConnection>& c, std::string_view text);
  std::string hello(uint64_t connection, const nlohmann::json& message);
  bool operator_connection(uint64_t connection);
  /// Makes `connection` the one in control and tells every client.
  std::string take_control(uint64_t connection);
  /// The error that names the holder when another connection is in control and `op` is not stop.
  std::optional<std::string> control_refusal(uint64_t connection, const std::string& op);
  /// The first operator to fly takes control when nobody holds it.
  void take_if_free(uint64_t connection);
  std::string operator_op(const std::string& op, const nlohmann::json& message);
  std::vector<std::shared_ptr<WsConnection>> connections();
  void tell_everyone(const std::string& text, uint64_t except = 0);

  StationOptions options_;
  EpisodeStore* store_;
  std::unique_ptr<dds::Participant> participant_;  // with a remote vehicle
  std::mutex vehicle_busy_;                        // its one flight at a time
  TopicBus bus_;
  nav::SceneCache scenes_;
  std::mutex mutex_;  // views_, flights_, clients_, controller_
  std::map<std::string, std::unique_ptr<SceneViews>> views_;
  std::map<std::string, std::shared_ptr<Flight>> flights_;
  std::map<uint64_t, Client> clients_;
  uint64_t controller_ = 0;   // the operator connection in control; 0: none
  std::mutex control_order_;  // holder changes reach the clients in the order they happen
  RateLimiter view_limit_;    // per connection
  RateLimiter viewer_views_;  // all viewers together
  int next_flight_ = 1;
  int next_comparison_ = 1;
  std::atomic<bool> closing_{false};
  std::atomic<uint64_t> published_{0}, recorded_{0};  // for wait_idle
  Subscription recorder_sub_, fanout_sub_;
  std::thread recorder_, fanout_;
  std::unique_ptr<FoxgloveLive> foxglove_;  // after bus_: it goes first
};

}  // namespace skytopia::server::station
