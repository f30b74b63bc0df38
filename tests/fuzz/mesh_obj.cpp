// Fuzz target: a collision mesh as OBJ text: vertices, and faces with negative and out-of-range
// indices.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/scene/mesh_io.h"
#include "tests/fuzz/fuzz_input.h"

using namespace skytopia;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::input_errors_only([&] { scene::read_mesh(fuzz::as_file(data, size, "in.obj")); });
  return 0;
}
