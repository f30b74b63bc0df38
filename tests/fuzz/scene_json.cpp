// Fuzz target: a scene folder's scene.json.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/scene/scene_spec.h"
#include "tests/fuzz/fuzz_input.h"

using namespace skytopia;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::input_errors_only(
      [&] { scene::parse_scene_spec(std::string(fuzz::as_text(data, size)), "scene.json"); });
  return 0;
}
