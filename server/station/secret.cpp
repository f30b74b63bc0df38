#include "server/station/secret.h"

#include <algorithm>
#include <cstddef>

namespace skytopia::server::station {

bool same_secret(std::string_view given, std::string_view secret) {
  // Every byte is read and folded into one difference, so no early exit tells where a guess
  // went wrong; a length mismatch is folded in the same way.
  size_t difference = given.size() ^ secret.size();
  const size_t n = std::max(given.size(), secret.size());
  for (size_t i = 0; i < n; ++i) {
    const unsigned char a = i < given.size() ? static_cast<unsigned char>(given[i]) : 0;
    const unsigned char b = i < secret.size() ? static_cast<unsigned char>(secret[i]) : 0;
    difference |= static_cast<size_t>(a ^ b);
  }
  return difference == 0 && !secret.empty();
}

}  // namespace skytopia::server::station
