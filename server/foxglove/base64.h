// Standard base64 with padding (RFC 4648), as Foxglove's JSON messages carry bytes.
//
//   std::string out = R"({"data":")";
//   foxglove::append_base64(jpeg, &out);
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace skytopia::server::foxglove {

/// Appends the base64 text of `bytes` to `out`, growing it once.
void append_base64(std::span<const uint8_t> bytes, std::string* out);

}  // namespace skytopia::server::foxglove
