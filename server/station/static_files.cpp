#include "server/station/static_files.h"

#include <filesystem>
#include <system_error>

namespace skytopia::server::station {

namespace fs = std::filesystem;

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// True when a decoded path may be looked up at all: no NUL, no backslash, no ".." segment.
bool acceptable(const std::string& path) {
  if (path.size() > kMaxStaticPath) return false;
  if (path.find('\0') != std::string::npos || path.find('\\') != std::string::npos) return false;
  size_t begin = 0;
  while (begin <= path.size()) {
    size_t end = path.find('/', begin);
    if (end == std::string::npos) end = path.size();
    if (path.compare(begin, end - begin, "..") == 0) return false;
    begin = end + 1;
  }
  return true;
}

// True when `p` is `root` or lies below it (both canonical).
bool is_under(const fs::path& p, const fs::path& root) {
  auto r = root.begin(), q = p.begin();
  for (; r != root.end(); ++r, ++q)
    if (q == p.end() || *q != *r) return false;
  return true;
}

}  // namespace

std::optional<std::string> percent_decode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '%') {
      out += text[i];
      continue;
    }
    if (i + 2 >= text.size()) return std::nullopt;
    const int hi = hex_value(text[i + 1]), lo = hex_value(text[i + 2]);
    if (hi < 0 || lo < 0) return std::nullopt;
    out += static_cast<char>(hi * 16 + lo);
    i += 2;
  }
  return out;
}

std::optional<std::string> static_file(const std::string& root, std::string_view target) {
  const std::string_view raw = target.substr(0, target.find('?'));
  if (raw.size() > 3 * kMaxStaticPath) return std::nullopt;
  std::optional<std::string> path = percent_decode(raw);
  if (!path || !acceptable(*path)) return std::nullopt;
  if (path->empty() || path->back() == '/') *path += "index.html";
  // Relative, whatever slashes it starts with: "//etc/passwd" must not replace the root.
  const fs::path relative = path->substr(path->find_first_not_of('/'));
  std::error_code ec;
  const fs::path base = fs::canonical(root, ec);
  if (ec) return std::nullopt;
  const fs::path file = fs::weakly_canonical(base / relative, ec);
  if (ec || !is_under(file, base) || !fs::is_regular_file(file, ec)) return std::nullopt;
  return file.string();
}

}  // namespace skytopia::server::station
