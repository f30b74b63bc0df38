// The Foxglove WebSocket protocol (github.com/foxglove/ws-protocol, docs/spec.md), the parts that
// are pure: the server's JSON messages, the binary Message Data frame, and a client's
// subscriptions changed by its subscribe and unsubscribe ops. Sockets live in server/station.
//
//   foxglove::Subscriptions subs({1, 2, 3});           // the advertised channel ids
//   conn.send(foxglove::server_info_json("skytopia", session, {}));
//   conn.send(foxglove::advertise_json(channels));
//   for (const std::string& status : subs.apply(client_text).statuses) conn.send(status);
//   for (uint32_t sub : subs.of_channel(2))
//     conn.send_binary(foxglove::message_data(sub, now_ns, payload_json));
//
// The server advertises no capability: a client may subscribe and unsubscribe, nothing else, so
// every client only watches. Whatever a client sends (malformed JSON, an unknown op, an unknown
// channel or subscription, wrong types) comes back as one status message (level error) naming
// the problem; apply() never throws for a client's text. Each client holds at most one
// subscription per channel, so its subscriptions are bounded by the channels advertised.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace skytopia::server::foxglove {

/// The subprotocol names of the protocol, in the server's order of preference: the current SDK's
/// (foxglove.sdk.v1, which foxglove_bridge 3.x and the SDK insist on) and the older clients'.
inline constexpr std::array<std::string_view, 2> kSubprotocols = {"foxglove.sdk.v1",
                                                                  "foxglove.websocket.v1"};
/// True for a name in kSubprotocols.
bool is_foxglove_subprotocol(std::string_view name);

/// One advertised channel.
struct Channel {
  uint32_t id = 0;
  std::string topic;
  std::string encoding;  ///< of the messages: "json"
  std::string schema_name;
  std::string schema;           ///< its text
  std::string schema_encoding;  ///< "jsonschema"
};

enum class StatusLevel : int { kInfo = 0, kWarning = 1, kError = 2 };

/// {"op":"serverInfo"}: the server's name, no capabilities, no client encodings, `metadata` and
/// `session_id` (a new one tells a client the server restarted).
std::string server_info_json(const std::string& name, const std::string& session_id,
                             const std::map<std::string, std::string>& metadata);
/// {"op":"advertise","channels":[...]}.
std::string advertise_json(std::span<const Channel> channels);
/// {"op":"unadvertise","channelIds":[...]}.
std::string unadvertise_json(std::span<const uint32_t> channel_ids);
/// {"op":"status","level":L,"message":...}.
std::string status_json(StatusLevel level, const std::string& message);

inline constexpr uint8_t kMessageDataOpcode = 0x01;
inline constexpr size_t kMessageDataHeaderBytes = 1 + 4 + 8;
/// The binary Message Data frame: opcode 0x01, the subscription id (uint32), the timestamp in
/// nanoseconds (uint64), both little-endian, then the payload.
std::vector<uint8_t> message_data(uint32_t subscription, uint64_t timestamp_ns,
                                  std::string_view payload);

/// One client's subscriptions: subscription id (the client's choice) → channel id.
class Subscriptions {
 public:
  /// `channels`: the ids advertised to this client; subscribing to any other is refused.
  explicit Subscriptions(std::vector<uint32_t> channels);

  struct Outcome {
    std::vector<std::string> statuses;  ///< status texts to answer with; empty when all went well
    std::vector<uint32_t> added;        ///< subscriptions made by this op
    std::vector<uint32_t> removed;      ///< subscriptions ended by this op
  };
  /// Applies a client's text message. The valid entries of a subscribe or unsubscribe take
  /// effect; the others give one status that names the first problem and counts the rest.
  Outcome apply(std::string_view text);

  /// The subscriptions to `channel`: none or one.
  std::vector<uint32_t> of_channel(uint32_t channel) const;
  /// The channel a subscription is to; nullopt for an unknown subscription.
  std::optional<uint32_t> channel_of(uint32_t subscription) const;
  /// Current number of subscriptions.
  size_t size() const { return channel_of_.size(); }

 private:
  struct Problems;
  void subscribe(const nlohmann::json& entries, Problems* problems, std::vector<uint32_t>* added);
  void unsubscribe(const nlohmann::json& ids, Problems* problems, std::vector<uint32_t>* removed);

  std::vector<uint32_t> channels_;           // sorted
  std::map<uint32_t, uint32_t> channel_of_;  // subscription → channel
};

}  // namespace skytopia::server::foxglove
