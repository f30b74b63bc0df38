// The station's live flights for Foxglove and Lichtblick: one Foxglove WebSocket session per
// connection, fed from the topic bus on the channels of server/foxglove/flight_channels.h, the
// same as a recording's MCAP file.
//
//   station::FoxgloveLive live(&bus, {.name = "skytopia 0.4", .session_id = "1766..."});
//   live.open(connection);          // serverInfo, then advertise: /camera, /pose, /tf, ...
//   live.text(connection, text);    // subscribe / unsubscribe; anything else gets a status
//   live.close(connection);
//
// What each channel carries: /camera every streamed JPEG frame; /pose, /tf (world → body) and
// /telemetry every control step; /goal, /planned_path, /tf's fixed body → camera transform, and
// the scene's /map (foxglove.Grid) and /points (foxglove.PointCloud, server/foxglove/
// scene_channels.h) when a flight starts, and the last of these again to whoever subscribes
// later, so a client that joins mid-flight still sees where it goes. Several flights at once
// share the channels.
// Messages are stamped with the wall clock (a frame with its render time), as Foxglove plays live
// data.
//
// Every Foxglove client only watches: the protocol's publishing, parameters and services are not
// offered (no capability), so no client can change a flight whatever token it holds, and viewers
// need none. Each subscription has its own bounded queue on the connection
// (WsConnection::send_binary_lane): a slow client loses its oldest messages per subscription and
// never slows the control loop, the browsers or the other Foxglove clients; an unsubscribe drops
// what its subscription still had waiting, and nothing of it is queued after. One thread of its own
// turns bus messages into Foxglove messages, once per message whoever subscribes; a bad client
// message gets a status, and the station carries on.
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "server/foxglove/flight_channels.h"
#include "server/foxglove/scene_channels.h"
#include "server/foxglove/ws_protocol.h"
#include "server/station/http_server.h"
#include "server/station/topic_bus.h"

namespace skytopia::server::station {

/// What /map and /points show of a scene.
struct SceneLayers {
  foxglove::MapLayer map;
  std::vector<float> points;  ///< [x, y, z, r, g, b] per point, as decimated_points gives them
};

struct FoxgloveLiveOptions {
  std::string name = "skytopia";  ///< serverInfo's name
  std::string session_id;         ///< serverInfo's sessionId: new with each run of the station
  std::map<std::string, std::string> metadata;
  size_t camera_queue = 4;  ///< camera frames one subscription may have waiting
  size_t queue = 64;        ///< messages waiting per subscription on the other channels
  /// The layers of a flight's scene (by catalogue id), asked for when it starts; unset or
  /// nullopt, /map and /points stay silent.
  std::function<std::optional<SceneLayers>(const std::string& scene)> scene_layers{};
};

class FoxgloveLive {
 public:
  /// Subscribes to `bus`, which must outlive this.
  FoxgloveLive(TopicBus* bus, FoxgloveLiveOptions options);
  /// Joins the forwarding thread.
  ~FoxgloveLive();
  FoxgloveLive(const FoxgloveLive&) = delete;
  FoxgloveLive& operator=(const FoxgloveLive&) = delete;

  /// A new client: serverInfo and the channels' advertisement.
  void open(const std::shared_ptr<WsConnection>& c);
  /// A client's text message: subscribe, unsubscribe, or a status back.
  void text(const std::shared_ptr<WsConnection>& c, std::string_view text);
  /// A client's binary message: the server takes none, so a status back.
  void binary(const std::shared_ptr<WsConnection>& c, size_t bytes);
  void close(const std::shared_ptr<WsConnection>& c);
  /// The advertised channels: the flight's in the order of foxglove::ChannelKind, then the
  /// scene's in the order of foxglove::SceneChannelKind.
  const std::vector<foxglove::Channel>& channels() const { return channels_; }
  /// Foxglove clients connected.
  size_t clients() const;

 private:
  struct Client {
    std::weak_ptr<WsConnection> connection;
    foxglove::Subscriptions subscriptions;
  };
  // A channel's place in channels_ (its id is one more).
  static constexpr size_t kSlots = foxglove::kChannelKinds + foxglove::kSceneChannelKinds;
  static size_t slot(foxglove::ChannelKind kind) { return static_cast<size_t>(kind); }
  static size_t slot(foxglove::SceneChannelKind kind) {
    return foxglove::kChannelKinds + static_cast<size_t>(kind);
  }
  /// One message for every subscriber of a channel, its payload made only when someone subscribes
  /// or `latch` keeps it for later subscribers (the once-per-flight messages).
  template <typename MakePayload>
  void send(size_t slot, uint64_t time_ns, const MakePayload& make, bool latch);
  void send_to(WsConnection& c, uint32_t subscription, size_t slot, uint64_t time_ns,
               std::string_view payload);
  void forward();
  void forward(const Message& m);
  void started(const FlightEvent& e);

  FoxgloveLiveOptions options_;
  std::vector<foxglove::Channel> channels_;
  mutable std::mutex mutex_;  // clients_, latched_
  std::map<uint64_t, Client> clients_;
  struct Latched {
    uint64_t time_ns = 0;
    std::string payload;
  };
  // The last flight's once-only messages, for subscribers that come later: the goal, the planned
  // path, the camera's transform on /tf, the map and the points.
  std::array<std::optional<Latched>, kSlots> latched_;
  std::atomic<bool> closing_{false};
  Subscription bus_sub_;
  std::thread thread_;
};

}  // namespace skytopia::server::station
