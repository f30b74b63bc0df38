// Fuzz target: a Foxglove WebSocket client's text message as the live endpoint reads it
// (server/foxglove/ws_protocol.h). Whatever comes, apply() must answer without throwing, every
// status must be JSON, and a client can never hold more subscriptions than there are channels.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "server/foxglove/ws_protocol.h"
#include "tests/fuzz/fuzz_input.h"

using namespace skytopia;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // One client across inputs, as one connection receives many messages.
  static server::foxglove::Subscriptions subscriptions({1, 2, 3, 4, 5, 6, 7, 8});
  const server::foxglove::Subscriptions::Outcome out =
      subscriptions.apply(fuzz::as_text(data, size));  // must not throw
  for (const std::string& status : out.statuses)
    if (nlohmann::json::parse(status, nullptr, false).is_discarded()) std::abort();
  if (out.statuses.size() > 1 || subscriptions.size() > 8) std::abort();
  return 0;
}
