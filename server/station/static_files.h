// Which file under the web root a request target names, if any: the one place that turns a URL
// from the network into a path on this machine.
//
//   std::optional<std::string> file = station::static_file("web/dist", "/assets/app.js?v=2");
//   if (!file) return reply(404);   // outside the root, a symlink out of it, or no such file
//
// The path part of the target is percent-decoded once, so "%2e%2e" is ".." and is refused, while
// a double-encoded "%252e" stays the literal name "%2e". Refused outright: a NUL, a backslash, a
// ".." segment, a malformed escape, an over-long path. What is left is joined to the root as a
// relative path (leading slashes never make it absolute), canonicalised with symlinks resolved,
// and served only if the result is a regular file still under the canonical root. "/" and any
// path ending in "/" name that folder's index.html.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace skytopia::server::station {

/// Longest decoded path looked up; longer targets name no file.
inline constexpr size_t kMaxStaticPath = 1024;

/// `text` with each %XY replaced by its byte; nullopt for a malformed escape.
std::optional<std::string> percent_decode(std::string_view text);

/// The canonical path of the regular file that `target` (path and query) names under `root`;
/// nullopt when it names nothing there or would leave the root.
std::optional<std::string> static_file(const std::string& root, std::string_view target);

}  // namespace skytopia::server::station
