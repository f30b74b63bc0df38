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
// /telemetry every control step; /goal, /planned_path and /tf's fixed body → camera transform when
// a flight starts, and the last of these again to whoever subscribes later, so a client that
// joins mid-flight still sees where it goes. Several flights at once share the channels.
// Messages are stamped with the wall clock (a frame with its render time), as Foxglove plays live
// data.
//
// Every Foxglove client only watches: the protocol's publishing, parameters and services are not
// offered (no capability), so no client can change a flight whatever token it holds, and viewers
// need none. Each subscription has its own bounded queue on the connection
// (WsConnection::send_binary_lane): a slow client loses its oldest messages per subscription and
// never slows the control loop, the browsers or the other Foxglove clients. One thread of its own
// turns bus messages into Foxglove messages, once per message whoever subscribes; a bad client
// message gets a status, and the station carries on.
#pragma once

#include <array>
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "server/foxglove/flight_channels.h"
#include "server/foxglove/ws_protocol.h"
#include "server/station/http_server.h"
#include "server/station/topic_bus.h"

namespace skytopia::server::station {

struct FoxgloveLiveOptions {
  std::string name = "skytopia";  ///< serverInfo's name
  std::string session_id;         ///< serverInfo's sessionId: new with each run of the station
  std::map<std::string, std::string> metadata;
  size_t camera_queue = 4;  ///< camera frames one subscription may have waiting
  size_t queue = 64;        ///< messages waiting per subscription on the other channels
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
  /// The advertised channels, in the order of foxglove::ChannelKind.
  const std::vector<foxglove::Channel>& channels() const { return channels_; }
  /// Foxglove clients connected.
  size_t clients() const;

 private:
  struct Client {
    std::weak_ptr<WsConnection> connection;
    foxglove::Subscriptions subscriptions;
  };
  /// One message for every subscriber of a channel, its payload made only when someone subscribes
  /// or `latch` keeps it for later subscribers (the once-per-flight messages).
  template <typename MakePayload>
  void send(foxglove::ChannelKind kind, uint64_t time_ns, const MakePayload& make, bool latch);
  void send_to(WsConnection& c, uint32_t subscription, foxglove::ChannelKind kind, uint64_t time_ns,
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
  // path, and the camera's transform on /tf.
  std::array<std::optional<Latched>, foxglove::kChannelKinds> latched_;
  std::atomic<bool> closing_{false};
  Subscription bus_sub_;
  std::thread thread_;
};

}  // namespace skytopia::server::station
