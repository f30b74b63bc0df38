#include "server/foxglove/ws_protocol.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

namespace skytopia::server::foxglove {

namespace {

using nlohmann::json;

void put_le(uint8_t* out, uint64_t v, int bytes) {
  for (int k = 0; k < bytes; ++k) out[k] = static_cast<uint8_t>(v >> (8 * k));
}

// A uint32 field of an object: the protocol's ids. nullopt when missing, not an integer, or out
// of range.
std::optional<uint32_t> uint32_field(const json& object, const char* key) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number_integer()) return std::nullopt;
  if (it->is_number_unsigned()) {
    const uint64_t v = it->get<uint64_t>();
    if (v > std::numeric_limits<uint32_t>::max()) return std::nullopt;
    return static_cast<uint32_t>(v);
  }
  const int64_t v = it->get<int64_t>();
  if (v < 0 || v > std::numeric_limits<uint32_t>::max()) return std::nullopt;
  return static_cast<uint32_t>(v);
}

// The JSON of an entry a status quotes, cut short so a huge entry gives a short status.
std::string quoted(const json& entry) {
  constexpr size_t kMax = 80;
  std::string s = entry.dump();
  if (s.size() > kMax) s = s.substr(0, kMax) + "...";
  return s;
}

}  // namespace

bool is_foxglove_subprotocol(std::string_view name) {
  return std::find(kSubprotocols.begin(), kSubprotocols.end(), name) != kSubprotocols.end();
}

std::string server_info_json(const std::string& name, const std::string& session_id,
                             const std::map<std::string, std::string>& metadata) {
  return json({{"op", "serverInfo"},
               {"name", name},
               {"capabilities", json::array()},
               {"supportedEncodings", json::array()},
               {"metadata", metadata},
               {"sessionId", session_id}})
      .dump();
}

std::string advertise_json(std::span<const Channel> channels) {
  json list = json::array();
  for (const Channel& c : channels)
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  return json({{"op", "advertise"}, {"channels", list}}).dump();
}

std::string unadvertise_json(std::span<const uint32_t> channel_ids) {
  return json({{"op", "unadvertise"},
               {"channelIds", std::vector<uint32_t>(channel_ids.begin(), channel_ids.end())}})
      .dump();
}

std::string status_json(StatusLevel level, const std::string& message) {
  // Invalid UTF-8 that a client sent and a status quotes is replaced, never thrown on.
  return json({{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}})
      .dump(-1, ' ', false, json::error_handler_t::replace);
}

std::vector<uint8_t> message_data(uint32_t subscription, uint64_t timestamp_ns,
                                  std::string_view payload) {
  std::vector<uint8_t> out(kMessageDataHeaderBytes + payload.size());
  out[0] = kMessageDataOpcode;
  put_le(out.data() + 1, subscription, 4);
  put_le(out.data() + 5, timestamp_ns, 8);
  if (!payload.empty())
    std::memcpy(out.data() + kMessageDataHeaderBytes, payload.data(), payload.size());
  return out;
}

// The problems of one op: the first is told, the others counted.
struct Subscriptions::Problems {
  std::string first;
  size_t count = 0;
  void add(std::string problem) {
    if (count++ == 0) first = std::move(problem);
  }
};

Subscriptions::Subscriptions(std::vector<uint32_t> channels) : channels_(std::move(channels)) {
  std::sort(channels_.begin(), channels_.end());
}

Subscriptions::Outcome Subscriptions::apply(std::string_view text) {
  Outcome out;
  const auto refuse = [&](const std::string& message) {
    out.statuses.push_back(status_json(StatusLevel::kError, message));
    return out;
  };
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return refuse("malformed JSON: a client message is one JSON object");
  if (!j.is_object()) return refuse("not a JSON object: a client message is one JSON object");
  const auto op = j.find("op");
  if (op == j.end() || !op->is_string()) return refuse("missing string field 'op'");
  const std::string name = op->get<std::string>();
  Problems problems;
  if (name == "subscribe") {
    const auto entries = j.find("subscriptions");
    if (entries == j.end() || !entries->is_array())
      return refuse("subscribe: 'subscriptions' must be an array of {id, channelId}");
    subscribe(*entries, &problems, &out.added);
  } else if (name == "unsubscribe") {
    const auto ids = j.find("subscriptionIds");
    if (ids == j.end() || !ids->is_array())
      return refuse("unsubscribe: 'subscriptionIds' must be an array of subscription ids");
    unsubscribe(*ids, &problems, &out.removed);
  } else {
    return refuse("op '" + name +
                  "' is not supported: this server has no capabilities, so a client may only "
                  "subscribe and unsubscribe");
  }
  if (problems.count > 0) {
    std::string message = name + ": " + problems.first;
    if (problems.count > 1)
      message += " (and " + std::to_string(problems.count - 1) + " more refused)";
    refuse(message);
  }
  return out;
}

void Subscriptions::subscribe(const json& entries, Problems* problems,
                              std::vector<uint32_t>* added) {
  for (const json& e : entries) {
    const std::optional<uint32_t> id = e.is_object() ? uint32_field(e, "id") : std::nullopt;
    const std::optional<uint32_t> channel =
        e.is_object() ? uint32_field(e, "channelId") : std::nullopt;
    if (!id || !channel) {
      problems->add(quoted(e) + " is not {\"id\": uint32, \"channelId\": uint32}");
    } else if (!std::binary_search(channels_.begin(), channels_.end(), *channel)) {
      problems->add("unknown channel " + std::to_string(*channel));
    } else if (channel_of_.count(*id)) {
      problems->add("subscription id " + std::to_string(*id) + " is in use");
    } else if (!of_channel(*channel).empty()) {
      problems->add("channel " + std::to_string(*channel) + " is subscribed already");
    } else {
      channel_of_[*id] = *channel;
      added->push_back(*id);
    }
  }
}

void Subscriptions::unsubscribe(const json& ids, Problems* problems,
                                std::vector<uint32_t>* removed) {
  for (const json& e : ids) {
    const std::optional<uint32_t> id =
        e.is_number_integer() ? uint32_field(json{{"id", e}}, "id") : std::nullopt;
    if (!id)
      problems->add(quoted(e) + " is not a subscription id");
    else if (channel_of_.erase(*id) == 0)
      problems->add("unknown subscription " + std::to_string(*id));
    else
      removed->push_back(*id);
  }
}

std::vector<uint32_t> Subscriptions::of_channel(uint32_t channel) const {
  std::vector<uint32_t> out;
  for (const auto& [subscription, c] : channel_of_)
    if (c == channel) out.push_back(subscription);
  return out;
}

std::optional<uint32_t> Subscriptions::channel_of(uint32_t subscription) const {
  const auto it = channel_of_.find(subscription);
  if (it == channel_of_.end()) return std::nullopt;
  return it->second;
}

}  // namespace skytopia::server::foxglove
