// The frozen benchmarks shipped in assets/benchmark/, and the catalogue check every episode file
// gets before it is flown.
//
//   std::string file = cli::benchmark_file("ood");   // assets/benchmark/ood.json
//   cli::check_catalogue_version(set, file);          // InputError if sampled on other scenes
#pragma once

#include <string>
#include <vector>

#include "engine/eval/episode.h"

namespace skytopia::server::cli {

/// The names `eval --benchmark` takes: "ood" (the paper's protocol on the OOD scenes) and "val"
/// (train scenes, for model selection).
const std::vector<std::string>& benchmark_names();

/// The file of a shipped benchmark; InputError naming "--benchmark" for an unknown name or a
/// missing file.
std::string benchmark_file(const std::string& name);

/// InputError naming `file` when `set` says it was sampled on another catalogue version than this
/// build generates: its episodes would start and end in other scenes' obstacles.
void check_catalogue_version(const eval::EpisodeSet& set, const std::string& file);

}  // namespace skytopia::server::cli
