#include "server/cli/args.h"

#include <cmath>
#include <filesystem>
#include <optional>
#include <sstream>

#include "engine/core/error.h"

namespace skytopia::server::cli {

std::vector<float> parse_numbers(const std::string& text, const std::string& input) {
  std::vector<float> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    size_t used = 0;
    float v = 0.f;
    try {
      v = std::stof(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(v)) {
      throw core::InputError(input, "'" + item + "' is not a number");
    }
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

std::vector<eval::GoalMode> parse_modes(const std::string& text, const std::string& input) {
  std::vector<eval::GoalMode> modes;
  for (const std::string& m : split_list(text)) {
    const std::optional<eval::GoalMode> mode = eval::parse_goal_mode(m);
    if (!mode) throw core::InputError(input, "'" + m + "' is not point, image or free");
    modes.push_back(*mode);
  }
  if (modes.empty()) throw core::InputError(input, "give at least one mode");
  return modes;
}

void make_file_folder(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::absolute(path).parent_path();
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec || !fs::is_directory(folder) || fs::is_directory(path))
    throw core::InputError(path, "cannot write the " + what +
                                     " there (not a file path in a folder that can be created)");
}

}  // namespace skytopia::server::cli
