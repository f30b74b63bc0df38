// Fuzz target: an INRIA 3DGS .ply, ascii or binary: its header, every property type, truncated
// data.
#include "engine/scene/gaussian_ply.h"

#include <cstddef>
#include <cstdint>
#include <string>

#include "tests/fuzz/fuzz_input.h"

using namespace skytopia;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::input_errors_only([&] { scene::read_gaussian_ply(fuzz::as_file(data, size, "in.ply")); });
  return 0;
}
