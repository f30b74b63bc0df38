// Fuzz target: a WebSocket text message as the ground station reads it. The flight and comparison
// fields are read with the station's own parsers, and the message goes through the station as a
// viewer's: JSON parsing, op dispatch and the role check (no token is configured, so the fuzzer
// can never start a flight).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "server/station/flight_request.h"
#include "server/station/ground_station.h"
#include "tests/fuzz/fuzz_input.h"

using namespace skytopia;
using server::station::WsConnection;

namespace {

// A client that drops whatever the station sends it.
class Sink : public WsConnection {
 public:
  uint64_t id() const override { return 1; }
  void send_text(std::string, bool) override {}
  void send_binary(std::shared_ptr<const std::vector<uint8_t>>, bool) override {}
  void send_binary_lane(std::shared_ptr<const std::vector<uint8_t>>, uint32_t, size_t) override {}
  void discard_lane(uint32_t) override {}
  const std::string& subprotocol() const override { return protocol_; }
  void close(std::string) override {}
  uint64_t dropped() const override { return 0; }
  uint64_t dropped_text() const override { return 0; }

 private:
  std::string protocol_;
};

// A station with no token (nobody is an operator) and an agent it can never be asked to fly.
server::station::StationOptions options() {
  server::station::StationOptions o;
  o.agents.agents = {{.name = "expert"}};
  o.agents.check = [](const std::string&, const std::string&) {};
  o.agents.make = [](const std::string&, const scene::Scene&) -> std::unique_ptr<eval::Agent> {
    __builtin_trap();  // a viewer started a flight
  };
  return o;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static server::station::GroundStation station(options(), nullptr);
  static const std::shared_ptr<WsConnection> client = [] {
    auto c = std::make_shared<Sink>();
    station.ws_open(c);
    return c;
  }();
  const std::string_view text = fuzz::as_text(data, size);
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_object()) {
    fuzz::input_errors_only([&] { server::station::read_flight(j, "fly"); });
    fuzz::input_errors_only([&] { server::station::read_comparison(j); });
  }
  station.ws_text(client, text);  // answers every message; must never throw
  return 0;
}
