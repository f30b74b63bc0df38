// Fuzz target: an episode file (a set, strict and lenient) and a single episode's JSON, as eval
// and the station read them.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/eval/episode.h"
#include "tests/fuzz/fuzz_input.h"

using namespace skytopia;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(fuzz::as_text(data, size));
  fuzz::input_errors_only([&] {
    const eval::EpisodeSet set = eval::parse_episodes(text, "episodes.json");
    eval::parse_episodes(eval::format_episodes(set), "formatted");  // what it writes, it reads
  });
  fuzz::input_errors_only([&] {
    std::vector<std::string> errors;
    eval::parse_episodes_lenient(text, "episodes.json", &errors);
  });
  fuzz::input_errors_only([&] { eval::parse_episode(text, "episode.json"); });
  return 0;
}
