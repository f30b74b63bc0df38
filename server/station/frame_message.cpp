#include "server/station/frame_message.h"

#include <cstring>

#include "server/station/protocol_constants.h"

namespace skytopia::server::station {

namespace {

void put_le(uint8_t* out, uint64_t v, int bytes) {
  for (int k = 0; k < bytes; ++k) out[k] = static_cast<uint8_t>(v >> (8 * k));
}

uint64_t get_le(const uint8_t* in, int bytes) {
  uint64_t v = 0;
  for (int k = 0; k < bytes; ++k) v |= static_cast<uint64_t>(in[k]) << (8 * k);
  return v;
}

static_assert(protocol::kFrameHeaderBytes == 4 + 4 + 4 + 8, "protocol.json's frame header");

}  // namespace

std::vector<uint8_t> encode_frame_message(const FrameHeader& h, std::span<const uint8_t> jpeg) {
  std::vector<uint8_t> out(protocol::kFrameHeaderBytes + jpeg.size());
  std::memcpy(out.data(), protocol::kFrameMagic.data(), 4);
  put_le(out.data() + 4, h.flight, 4);
  put_le(out.data() + 8, h.step, 4);
  put_le(out.data() + 12, h.render_time_us, 8);
  if (!jpeg.empty())
    std::memcpy(out.data() + protocol::kFrameHeaderBytes, jpeg.data(), jpeg.size());
  return out;
}

std::optional<FrameHeader> decode_frame_header(std::span<const uint8_t> m) {
  if (m.size() < protocol::kFrameHeaderBytes ||
      std::memcmp(m.data(), protocol::kFrameMagic.data(), 4) != 0)
    return std::nullopt;
  return FrameHeader{static_cast<uint32_t>(get_le(m.data() + 4, 4)),
                     static_cast<uint32_t>(get_le(m.data() + 8, 4)), get_le(m.data() + 12, 8)};
}

}  // namespace skytopia::server::station
