// The WebSocket side of the ground station: each client's messages, its role, and which operator
// connection is in control (ground_station.h has the protocol).
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"
#include "server/foxglove/ws_protocol.h"
#include "server/station/flight_request.h"
#include "server/station/ground_station.h"
#include "server/station/ground_station_parts.h"
#include "server/station/protocol_constants.h"

namespace skytopia::server::station {

namespace {

using nlohmann::json;

// The connection in control, or null when none is.
json holder_json(uint64_t holder) { return holder ? json(holder) : json(nullptr); }

// {"op":"control","holder":N}.
json control_message(uint64_t holder) {
  return {{"op", "control"}, {"holder", holder_json(holder)}};
}

// A connection that asked for a Foxglove subprotocol in its handshake.
bool speaks_foxglove(const WsConnection& c) {
  return foxglove::is_foxglove_subprotocol(c.subprotocol());
}

}  // namespace

std::vector<std::string> GroundStation::subprotocols() const {
  return {foxglove::kSubprotocols.begin(), foxglove::kSubprotocols.end()};
}

void GroundStation::ws_open(const std::shared_ptr<WsConnection>& c) {
  if (speaks_foxglove(*c)) return foxglove_->open(c);
  std::lock_guard<std::mutex> lock(mutex_);
  clients_[c->id()] = {c, false};
}

void GroundStation::ws_close(const std::shared_ptr<WsConnection>& c) {
  if (speaks_foxglove(*c)) return foxglove_->close(c);
  std::lock_guard<std::mutex> order(control_order_);
  bool released = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    clients_.erase(c->id());
    released = controller_ == c->id();
    if (released) controller_ = 0;
  }
  if (released) tell_everyone(control_message(0).dump());
}

void GroundStation::ws_binary(const std::shared_ptr<WsConnection>& c, size_t bytes) {
  if (speaks_foxglove(*c)) return foxglove_->binary(c, bytes);
  c->send_text(error_message("binary message of " + std::to_string(bytes) +
                             " bytes: the protocol is JSON text")
                   .dump());
}

void GroundStation::ws_text(const std::shared_ptr<WsConnection>& c, std::string_view text) {
  if (speaks_foxglove(*c)) return foxglove_->text(c, text);
  c->send_text(handle(c, text));
}

std::vector<std::shared_ptr<WsConnection>> GroundStation::connections() {
  std::vector<std::shared_ptr<WsConnection>> out;
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [id, client] : clients_)
    if (auto p = client.connection.lock()) out.push_back(std::move(p));
  return out;
}

void GroundStation::tell_everyone(const std::string& text, uint64_t except) {
  for (const std::shared_ptr<WsConnection>& c : connections())
    if (c->id() != except) c->send_text(text);
}

std::string GroundStation::handle(const std::shared_ptr<WsConnection>& c, std::string_view text) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return error_message("not a JSON object").dump();
  if (!j.contains("op") || !j["op"].is_string())
    return error_message("missing string field 'op'").dump();
  const std::string op = j["op"];
  const auto& ops = protocol::kOperatorOps;
  try {
    if (op == "ping") return json({{"op", "pong"}}).dump();
    if (op == "hello") return hello(c->id(), j);
    if (std::find(ops.begin(), ops.end(), op) == ops.end())
      return error_message("unknown op '" + op + "'", op).dump();
    if (!operator_connection(c->id()))
      return error_message("'" + op + "' needs the operator token (send hello with it)", op).dump();
    if (op == "take_control") return take_control(c->id());
    if (const std::optional<std::string> refusal = control_refusal(c->id(), op)) return *refusal;
    std::string reply = operator_op(op, j);  // throws for a bad request, which takes nothing
    if (op == "fly" || op == "compare") take_if_free(c->id());
    return reply;
  } catch (const core::InputError& e) {
    return error_message(e.what(), op).dump();
  }
}

std::string GroundStation::hello(uint64_t connection, const json& j) {
  const bool is_operator =
      j.contains("token") && j["token"].is_string() && this->is_operator(j["token"]);
  std::lock_guard<std::mutex> lock(mutex_);
  clients_[connection].operator_role = is_operator;
  return json({{"op", "welcome"},
               {"role", is_operator ? "operator" : "viewer"},
               {"connection", connection},
               {"control", holder_json(controller_)}})
      .dump();
}

bool GroundStation::operator_connection(uint64_t connection) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = clients_.find(connection);
  return it != clients_.end() && it->second.operator_role;
}

std::string GroundStation::take_control(uint64_t connection) {
  std::lock_guard<std::mutex> order(control_order_);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    controller_ = connection;
  }
  const std::string text = control_message(connection).dump();
  tell_everyone(text, connection);  // the taker hears it as the answer
  return text;
}

std::optional<std::string> GroundStation::control_refusal(uint64_t connection,
                                                          const std::string& op) {
  if (op == "stop") return std::nullopt;  // any operator may always stop a flight
  uint64_t holder = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    holder = controller_;
  }
  if (holder == 0 || holder == connection) return std::nullopt;
  return error_message("operator connection " + std::to_string(holder) +
                           " is in control: send take_control to take it over",
                       op)
      .dump();
}

void GroundStation::take_if_free(uint64_t connection) {
  std::lock_guard<std::mutex> order(control_order_);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (controller_ != 0) return;
    controller_ = connection;
  }
  tell_everyone(control_message(connection).dump());
}

std::string GroundStation::operator_op(const std::string& op, const json& j) {
  if (op == "fly") return json({{"op", "flight"}, {"flight", fly(read_flight(j, op))}}).dump();
  if (op == "compare") {
    const Comparison cmp = compare(read_comparison(j));
    json flights = json::array();
    for (const auto& [agent, flight] : cmp.flights)
      flights.push_back({{"agent", agent}, {"flight", flight}});
    return json({{"op", "comparison"}, {"comparison", cmp.id}, {"flights", flights}}).dump();
  }
  const core::JsonReader r(j, op);
  const std::string flight = r.str("flight");
  const bool ok = op == "stop" ? stop(flight) : set_speed(flight, r.num("speed"));
  if (!ok) return error_message("no running flight '" + flight + "'", op).dump();
  return json({{"op", op == "stop" ? "stopping" : "speed_set"}, {"flight", flight}}).dump();
}

}  // namespace skytopia::server::station
