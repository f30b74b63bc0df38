// The operator token, compared in constant time: how long a check takes depends on the length of
// the guess, never on how much of it is right.
//
//   if (station::same_secret(request.token, options.token)) ...   // false when the secret is empty
#pragma once

#include <string_view>

namespace skytopia::server::station {

/// True when `given` equals a non-empty `secret`. Reads every byte of the longer of the two.
bool same_secret(std::string_view given, std::string_view secret);

}  // namespace skytopia::server::station
