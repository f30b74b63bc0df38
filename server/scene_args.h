// Command-line arguments shared by the verbs: scenes by id or folder, number lists.
//
//   std::string dir = server::scene_dir("indoor-01");   // generates catalogue scenes on first use
//   std::vector<float> p = server::parse_numbers("1,2.5,3", "--pose");
#pragma once

#include <string>
#include <vector>

namespace skytopia::server {

/// A scene folder as given, or the cache folder of a catalogue id, generated first if needed.
/// Throws core::InputError naming `target` otherwise.
std::string scene_dir(const std::string& target);

/// Comma-separated finite numbers; throws core::InputError naming `input` on anything else.
std::vector<float> parse_numbers(const std::string& text, const std::string& input);

/// Comma-separated words, empty items dropped.
std::vector<std::string> split_list(const std::string& text);

}  // namespace skytopia::server
