// What a checkpoint says about itself, in plain C++ (no torch): its "meta" JSON (the config, the
// normaliser, the step and the provenance) and the description in an installed policy's sidecar
// (assets/policy/NAME.json). checkpoint.h reads and writes the archives around them.
//
//   policy::CheckpointMeta meta = policy::parse_meta(text, "run/checkpoint.pt");
//   std::string again = policy::meta_json(meta).dump();
//   if (auto d = policy::sidecar_description(core::read_text_file(p), p)) agent.description = *d;
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "policy/config.h"
#include "policy/dataset.h"

namespace skytopia::policy {

struct CheckpointMeta {
  Config config;
  Normalizer normalizer;
  int64_t step = 0;           ///< optimizer steps taken
  bool deployed = false;      ///< holds only the backbone's control pathway and the head
  nlohmann::json provenance;  ///< free-form: data, command, commit, metrics
};

/// The meta as a checkpoint stores it, with its format tag.
nlohmann::json meta_json(const CheckpointMeta& m);
/// The meta of the checkpoint at `path` from its text; throws core::InputError naming `path`
/// unless it is a Skytopia meta whose every field is valid.
CheckpointMeta parse_meta(const std::string& text, const std::string& path);
/// The sidecar's "description" when it has one that is a string; throws core::InputError naming
/// `path` when the text is not JSON.
std::optional<std::string> sidecar_description(const std::string& text, const std::string& path);

}  // namespace skytopia::policy
