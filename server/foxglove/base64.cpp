#include "server/foxglove/base64.h"

namespace skytopia::server::foxglove {

void append_base64(std::span<const uint8_t> bytes, std::string* out) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const size_t start = out->size();
  out->resize(start + (bytes.size() + 2) / 3 * 4);
  char* o = out->data() + start;
  size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3, o += 4) {
    const uint32_t v = bytes[i] << 16 | bytes[i + 1] << 8 | bytes[i + 2];
    o[0] = kDigits[v >> 18], o[1] = kDigits[v >> 12 & 63], o[2] = kDigits[v >> 6 & 63];
    o[3] = kDigits[v & 63];
  }
  if (const size_t left = bytes.size() - i; left > 0) {
    const uint32_t v = bytes[i] << 16 | (left == 2 ? bytes[i + 1] << 8 : 0);
    o[0] = kDigits[v >> 18], o[1] = kDigits[v >> 12 & 63];
    o[2] = left == 2 ? kDigits[v >> 6 & 63] : '=';
    o[3] = '=';
  }
}

}  // namespace skytopia::server::foxglove
