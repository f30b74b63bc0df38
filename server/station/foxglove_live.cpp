#include "server/station/foxglove_live.h"

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <utility>

#include "engine/eval/episode.h"

namespace skytopia::server::station {

namespace {

using foxglove::ChannelKind;
using nlohmann::json;

uint64_t now_ns() {
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
}

using foxglove::SceneChannelKind;

// Channel ids are 1 + the channel's slot, the same for every client.
uint32_t channel_id(size_t slot) { return static_cast<uint32_t>(slot) + 1; }

foxglove::Channel channel(size_t slot, std::string_view topic, std::string_view schema,
                          std::string schema_text) {
  foxglove::Channel c;
  c.id = channel_id(slot);
  c.topic = topic;
  c.encoding = foxglove::kMessageEncoding;
  c.schema_name = schema;
  c.schema = std::move(schema_text);
  c.schema_encoding = foxglove::kSchemaEncoding;
  return c;
}

std::vector<uint32_t> ids_of(const std::vector<foxglove::Channel>& channels) {
  std::vector<uint32_t> ids;
  for (const foxglove::Channel& c : channels) ids.push_back(c.id);
  return ids;
}

// The station's live telemetry as the channels' body state: its one conversion.
foxglove::BodyState body_state(const Telemetry& t) {
  foxglove::BodyState b;
  b.step = t.step;
  b.time = t.time;
  b.position = t.position;
  b.orientation = t.orientation;
  b.velocity = t.velocity;
  b.command = {t.command_vx, t.command_vy, t.command_yaw_rate};
  b.clearance = t.clearance;
  b.goal_distance = t.goal_distance;
  return b;
}

}  // namespace

FoxgloveLive::FoxgloveLive(TopicBus* bus, FoxgloveLiveOptions options)
    : options_(std::move(options)) {
  for (const foxglove::ChannelDef& d : foxglove::flight_channels())
    channels_.push_back(channel(slot(d.kind), d.topic, d.schema, foxglove::schema_json(d.schema)));
  for (const foxglove::SceneChannelDef& d : foxglove::scene_channels())
    channels_.push_back(
        channel(slot(d.kind), d.topic, d.schema, foxglove::scene_schema_json(d.schema)));
  bus_sub_ = bus->subscribe({Topic::kFrame, Topic::kTelemetry, Topic::kFlightEvent}, 1 << 10);
  thread_ = std::thread([this] { forward(); });
}

FoxgloveLive::~FoxgloveLive() {
  closing_ = true;
  thread_.join();
}

size_t FoxgloveLive::clients() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return clients_.size();
}

void FoxgloveLive::open(const std::shared_ptr<WsConnection>& c) {
  // Queued before the client is listed, so nothing reaches it before it knows the channels.
  c->send_text(foxglove::server_info_json(options_.name, options_.session_id, options_.metadata));
  c->send_text(foxglove::advertise_json(channels_));
  std::lock_guard<std::mutex> lock(mutex_);
  clients_.insert_or_assign(c->id(), Client{c, foxglove::Subscriptions(ids_of(channels_))});
}

void FoxgloveLive::close(const std::shared_ptr<WsConnection>& c) {
  std::lock_guard<std::mutex> lock(mutex_);
  clients_.erase(c->id());
}

void FoxgloveLive::binary(const std::shared_ptr<WsConnection>& c, size_t bytes) {
  c->send_text(foxglove::status_json(foxglove::StatusLevel::kError,
                                     "binary message of " + std::to_string(bytes) +
                                         " bytes refused: this server takes no client messages "
                                         "(no clientPublish capability)"),
               true);
}

void FoxgloveLive::text(const std::shared_ptr<WsConnection>& c, std::string_view text) {
  foxglove::Subscriptions::Outcome outcome;
  std::vector<std::pair<uint32_t, size_t>> latecomers;  // new subscriptions with a latch
  std::array<std::optional<Latched>, kSlots> latched;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = clients_.find(c->id());
    if (it == clients_.end()) return;  // closed meanwhile
    outcome = it->second.subscriptions.apply(text);
    // What an ended subscription still has waiting is dropped: its id may be used again.
    for (uint32_t sub : outcome.removed) c->discard_lane(sub);
    for (uint32_t sub : outcome.added) {
      const size_t at = *it->second.subscriptions.channel_of(sub) - 1;
      if (latched_[at]) latecomers.emplace_back(sub, at);
    }
    if (!latecomers.empty()) latched = latched_;
  }
  // Statuses may be dropped like telemetry: a client that sends without reading cannot grow them.
  for (std::string& status : outcome.statuses) c->send_text(std::move(status), true);
  for (const auto& [sub, at] : latecomers) {
    const Latched& l = *latched[at];
    send_to(*c, sub, at, l.time_ns, l.payload);
  }
}

void FoxgloveLive::send_to(WsConnection& c, uint32_t subscription, size_t at, uint64_t time_ns,
                           std::string_view payload) {
  c.send_binary_lane(std::make_shared<const std::vector<uint8_t>>(
                         foxglove::message_data(subscription, time_ns, payload)),
                     subscription,
                     at == slot(ChannelKind::kCamera) ? options_.camera_queue : options_.queue);
}

template <typename MakePayload>
void FoxgloveLive::send(size_t at, uint64_t time_ns, const MakePayload& make, bool latch) {
  const auto subscribed = [&] {
    for (auto& [id, client] : clients_)
      if (!client.subscriptions.of_channel(channel_id(at)).empty()) return true;
    return false;
  };
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!latch && !subscribed()) return;
  }
  const std::string payload = make();  // outside the lock: a frame's base64, say
  // Queued under the lock, so that no message of a subscription follows its unsubscribe.
  std::lock_guard<std::mutex> lock(mutex_);
  if (latch) latched_[at] = Latched{time_ns, payload};
  for (auto& [id, client] : clients_)
    if (std::shared_ptr<WsConnection> c = client.connection.lock())
      for (uint32_t sub : client.subscriptions.of_channel(channel_id(at)))
        send_to(*c, sub, at, time_ns, payload);
}

void FoxgloveLive::forward() {
  Message m;
  while (!closing_) {
    if (!bus_sub_.pop(&m, std::chrono::milliseconds(50))) continue;
    try {
      forward(m);
    } catch (const std::exception& e) {  // a bug, reported; the live stream goes on
      std::fprintf(stderr, "skytopia serve: foxglove: %s\n", e.what());
    }
  }
}

void FoxgloveLive::forward(const Message& m) {
  if (const auto* fr = std::get_if<Frame>(&m)) {
    if (!fr->jpeg) return;
    const uint64_t t = fr->render_time_us * 1000;
    const auto camera = [&] { return foxglove::camera_json(t, *fr->jpeg); };
    send(slot(ChannelKind::kCamera), t, camera, false);
  } else if (const auto* tm = std::get_if<Telemetry>(&m)) {
    const foxglove::BodyState body = body_state(*tm);
    const uint64_t t = now_ns();
    const auto tf = [&] { return foxglove::body_tf_json(t, body); };
    const auto pose = [&] { return foxglove::pose_json(t, body); };
    const auto telemetry = [&] { return foxglove::telemetry_json(t, body); };
    send(slot(ChannelKind::kTf), t, tf, false);
    send(slot(ChannelKind::kPose), t, pose, false);
    send(slot(ChannelKind::kTelemetry), t, telemetry, false);
  } else if (const auto* e = std::get_if<FlightEvent>(&m)) {
    if (e->kind == "started" && !e->recorded) started(*e);
  }
}

void FoxgloveLive::started(const FlightEvent& e) {
  const json detail = json::parse(e.json, nullptr, false);
  if (detail.is_discarded() || !detail.contains("episode")) return;
  const eval::Episode episode = eval::parse_episode(detail["episode"].dump(), "flight " + e.flight);
  const uint64_t t = now_ns();
  const auto camera_tf = [&] { return foxglove::camera_tf_json(t); };
  const auto goal = [&] { return foxglove::goal_json(t, episode); };
  const auto path = [&] { return foxglove::planned_path_json(t, episode); };
  send(slot(ChannelKind::kTf), t, camera_tf, true);
  send(slot(ChannelKind::kGoal), t, goal, true);
  send(slot(ChannelKind::kPlannedPath), t, path, true);
  if (!options_.scene_layers || !detail.contains("scene") || !detail["scene"].is_string()) return;
  const std::optional<SceneLayers> layers = options_.scene_layers(detail["scene"]);
  if (!layers) return;
  const auto map = [&] { return foxglove::map_json(t, layers->map); };
  const auto points = [&] { return foxglove::points_json(t, layers->points); };
  send(slot(SceneChannelKind::kMap), t, map, true);
  send(slot(SceneChannelKind::kPoints), t, points, true);
}

}  // namespace skytopia::server::station
