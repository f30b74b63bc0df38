#include "tests/fuzz/fuzz_input.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace skytopia::fuzz {

namespace fs = std::filesystem;

const std::string& scratch_dir() {
  static const std::string dir = [] {
    const fs::path base =
        fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    const fs::path d = base / ("skytopia-fuzz-" + std::to_string(getpid()));
    fs::create_directories(d);
    return d.string();
  }();
  return dir;
}

std::string as_file(const uint8_t* data, size_t size, const std::string& name) {
  const std::string path = (fs::path(scratch_dir()) / name).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace skytopia::fuzz
