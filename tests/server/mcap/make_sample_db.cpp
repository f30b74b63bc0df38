// Writes the sample recordings of sample_recording.h into a new episode database, for the tests
// outside C++ (web/e2e/mcap_read.mjs) that export it with `skytopia export`:
//   make_sample_db DB    episode 1 on its own (60 steps, a frame of 40 kB every 2, so that its
//                        export takes two chunks), and comparison c1 of expert (episode 2, 40
//                        steps) and skytopia (episode 3, 25 steps)
#include <cstdio>
#include <exception>
#include <filesystem>

#include "server/station/episode_store.h"
#include "tests/server/mcap/sample_recording.h"

int main(int argc, char** argv) {
  namespace t = skytopia::testing;
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_sample_db DB (a file that does not exist yet)\n");
    return 2;
  }
  if (std::filesystem::exists(argv[1])) {
    std::fprintf(stderr, "make_sample_db: %s exists already\n", argv[1]);
    return 2;
  }
  try {
    skytopia::server::station::EpisodeStore store(argv[1]);
    t::record_sample_run(&store, {.steps = 60, .frame_every = 2, .frame_bytes = 40000});
    t::record_sample_run(&store, {.agent = "expert", .comparison = "c1", .steps = 40});
    t::record_sample_run(&store, {.agent = "skytopia", .comparison = "c1", .steps = 25});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_sample_db: %s\n", e.what());
    return 1;
  }
  return 0;
}
