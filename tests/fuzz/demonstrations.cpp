// Fuzz target: a demonstration shard (a tar of KEY.json, KEY.steps.npy and the .npy views) as
// training reads it: list_flights over a folder holding it, then every flight's steps and views.
#include "engine/eval/demonstrations.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "tests/fuzz/fuzz_input.h"

using namespace skytopia;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(fuzz::scratch_dir()) / "demos";
  fs::create_directories(dir / "shards");
  fuzz::input_errors_only([&] {
    fuzz::as_file(data, size, "demos/shards/000000.tar");
    for (const eval::FlightInfo& f : eval::list_flights(dir.string())) {
      fuzz::input_errors_only([&] { eval::read_steps(f); });
      for (const eval::TarMember* m : {&f.frames, &f.goals})
        if (!m->name.empty()) fuzz::input_errors_only([&] { eval::locate_views(f, *m); });
      if (!f.depth.name.empty())
        fuzz::input_errors_only([&] { eval::locate_views(f, f.depth, 1); });
    }
  });
  return 0;
}
