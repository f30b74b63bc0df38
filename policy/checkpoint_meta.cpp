#include "policy/checkpoint_meta.h"

#include <algorithm>
#include <cstdint>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"

namespace skytopia::policy {
namespace {

constexpr const char* kFormat = "skytopia-policy-1";

}  // namespace

nlohmann::json meta_json(const CheckpointMeta& m) {
  return {{"format", kFormat},
          {"config", config_json(m.config)},
          {"normalizer", normalizer_json(m.normalizer)},
          {"step", m.step},
          {"deployed", m.deployed},
          {"provenance", m.provenance}};
}

CheckpointMeta parse_meta(const std::string& text, const std::string& path) {
  const nlohmann::json j = core::parse_json(text, path + " meta");
  const core::JsonReader r(j, path);
  if (!r.has("format") || !j["format"].is_string() || j["format"] != kFormat)
    throw core::InputError(path, std::string("meta format is not ") + kFormat);
  CheckpointMeta m;
  if (!j.contains("config") || !j.contains("normalizer"))
    throw core::InputError(path, "meta lacks config or normalizer");
  m.config = parse_config(j["config"], path + " config");
  m.normalizer = parse_normalizer(j["normalizer"], path);
  if (r.has("step")) m.step = static_cast<int64_t>(std::min<uint64_t>(r.count("step"), INT64_MAX));
  if (r.has("deployed")) {
    if (!j["deployed"].is_boolean())
      throw core::InputError(path, "'deployed' must be true or false");
    m.deployed = j["deployed"].get<bool>();
  }
  if (j.contains("provenance")) m.provenance = j["provenance"];
  return m;
}

std::optional<std::string> sidecar_description(const std::string& text, const std::string& path) {
  const nlohmann::json j = core::parse_json(text, path);
  if (j.is_object() && j.contains("description") && j["description"].is_string())
    return j["description"].get<std::string>();
  return std::nullopt;
}

}  // namespace skytopia::policy
