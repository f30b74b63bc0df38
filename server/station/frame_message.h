// The binary WebSocket message that carries one camera frame (PROTOCOL.md): the magic "SKYF",
// the flight number and the control step as little-endian uint32, the render time as a
// little-endian uint64 of microseconds since the Unix epoch, then the JPEG.
//
//   std::vector<uint8_t> m = station::encode_frame_message({.flight = 3, .step = 40}, jpeg);
//   std::optional<station::FrameHeader> h = station::decode_frame_header(m);
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace skytopia::server::station {

struct FrameHeader {
  uint32_t flight = 0;  ///< the N of flight id "fN"
  uint32_t step = 0;
  uint64_t render_time_us = 0;
};

std::vector<uint8_t> encode_frame_message(const FrameHeader& header, std::span<const uint8_t> jpeg);
/// The header of a frame message; nullopt when it is too short or the magic is wrong.
std::optional<FrameHeader> decode_frame_header(std::span<const uint8_t> message);

}  // namespace skytopia::server::station
