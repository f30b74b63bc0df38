// Fuzz target: a request target from the network: the static-file resolver (percent-decoding,
// "..", symlinks, the root), and the API's query parsing.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "server/station/http_server.h"
#include "server/station/static_files.h"
#include "tests/fuzz/fuzz_input.h"

using namespace skytopia;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  static const std::string root = [] {
    const fs::path r = fs::path(fuzz::scratch_dir()) / "web";
    fs::create_directories(r / "assets");
    std::ofstream(r / "index.html") << "index";
    std::ofstream(r / "assets" / "app.js") << "app";
    std::ofstream(fs::path(fuzz::scratch_dir()) / "secret") << "outside";
    return fs::canonical(r).string();
  }();
  const std::string target(fuzz::as_text(data, size));
  server::station::percent_decode(target);
  if (const auto file = server::station::static_file(root, target))
    if (file->rfind(root + "/", 0) != 0) __builtin_trap();  // a file outside the root: the bug
  server::station::HttpRequest request;
  request.target = target;
  request.path();
  const std::map<std::string, std::string> query = request.query();
  for (const auto& entry : query)
    fuzz::input_errors_only([&] { server::station::query_number(query, entry.first); });
  return 0;
}
