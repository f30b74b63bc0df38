// Whole-file I/O and input-text helpers shared by every scene reader and writer.
//
//   std::vector<char> bytes = scene::read_file_bytes(path);   // InputError if missing or empty
//   if (scene::lower_extension(path) == ".splat") ...
//   throw core::InputError(path, "unknown keyword " + scene::quote_input(word));
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/memory.h"

namespace skytopia::scene {

/// Reads the whole file at `path`. Throws core::InputError when it cannot be opened or read, or is
/// empty.
std::vector<char> read_file_bytes(const std::string& path);
/// Replaces the file at `path` with `bytes`. Throws core::InputError when it cannot be written.
void write_file_bytes(const std::string& path, std::span<const char> bytes);
/// The extension of `path` in lower case with its dot (".ply"), or "" when it has none; readers
/// choose the format by it.
std::string lower_extension(const std::string& path);

/// `text` from an input file in single quotes for an error message: printable, on one line and cut
/// to 40 characters.
std::string quote_input(std::string_view text);
/// The words of one line of text, split at spaces and tabs.
std::vector<std::string_view> split_words(std::string_view line);

}  // namespace skytopia::scene
