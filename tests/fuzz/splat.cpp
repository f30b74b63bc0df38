// Fuzz target: an antimatter15 .splat: 32-byte records, of any length.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/scene/splat_reader.h"
#include "tests/fuzz/fuzz_input.h"

using namespace skytopia;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::input_errors_only([&] { scene::read_splat(fuzz::as_file(data, size, "in.splat")); });
  return 0;
}
