// What every fuzz target (tests/fuzz/*.cpp) shares: the input as a file, for readers that take a
// path, and the one kind of exception a parser may answer bad input with.
//
//   extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
//     skytopia::fuzz::input_errors_only([&] { scene::read_splat(fuzz::as_file(data, size,
//     "a.splat")); }); return 0;
//   }
//
// A parser must refuse bad input with one core::InputError. Anything else, another exception, a
// crash, a leak, undefined behaviour or a huge allocation, is a finding: the fuzzer stops on it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "engine/core/error.h"

namespace skytopia::fuzz {

/// Writes the input to `name` in this process's scratch folder (in /dev/shm when there is one)
/// and returns its path. Each call overwrites the last.
std::string as_file(const uint8_t* data, size_t size, const std::string& name);

/// The scratch folder itself, for targets that read a folder.
const std::string& scratch_dir();

inline std::string_view as_text(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Runs `parse`, taking core::InputError as the parser's right answer to bad input.
template <class F>
void input_errors_only(F&& parse) {
  try {
    parse();
  } catch (const core::InputError&) {
  }
}

}  // namespace skytopia::fuzz
