// Fuzz target: what a checkpoint says about itself, its meta JSON (the whole training config,
// the normaliser and the provenance), and an installed policy's sidecar; a parsed meta must
// write back to a meta that parses the same.
#include "policy/checkpoint_meta.h"

#include <cstddef>
#include <cstdint>
#include <string>

#include "tests/fuzz/fuzz_input.h"

using namespace skytopia;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(fuzz::as_text(data, size));
  fuzz::input_errors_only([&] {
    const policy::CheckpointMeta meta = policy::parse_meta(text, "checkpoint.pt");
    const std::string again = policy::meta_json(meta).dump();
    if (policy::meta_json(policy::parse_meta(again, "again")).dump() != again) __builtin_trap();
  });
  fuzz::input_errors_only([&] { policy::sidecar_description(text, "skytopia.json"); });
  return 0;
}
