#include "server/foxglove/scene_channels.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "server/foxglove/base64.h"
#include "server/foxglove/flight_channels.h"

namespace skytopia::server::foxglove {
namespace {

using nlohmann::json;

constexpr SceneChannelDef kChannels[] = {
    {SceneChannelKind::kMap, "/map", "foxglove.Grid",
     "the occupancy grid goals are checked against, once per flight"},
    {SceneChannelKind::kPoints, "/points", "foxglove.PointCloud",
     "the scene's Gaussian centres, decimated, once per flight"},
};
static_assert(std::size(kChannels) == kSceneChannelKinds);

// foxglove.NumericType.
constexpr int kUint8 = 1, kFloat32 = 7;
constexpr size_t kPointBytes = 16;  // x, y, z float32; r, g, b, a uint8
static_assert(std::endian::native == std::endian::little, "points are copied as host floats");

json integer() { return {{"type", "integer"}, {"minimum", 0}}; }
json number() { return {{"type", "number"}}; }
json object(const std::string& title, const json& properties) {
  json required = json::array();
  for (const auto& [key, value] : properties.items()) required.push_back(key);
  return {{"title", title}, {"type", "object"}, {"properties", properties}, {"required", required}};
}
json vector3_schema() {
  return object("foxglove.Vector3", {{"x", number()}, {"y", number()}, {"z", number()}});
}
json common_properties() {
  return {
      {"timestamp", object("time", {{"sec", integer()}, {"nsec", integer()}})},
      {"frame_id", {{"type", "string"}}},
      {"pose",
       object("foxglove.Pose",
              {{"position", vector3_schema()},
               {"orientation",
                object("foxglove.Quaternion",
                       {{"x", number()}, {"y", number()}, {"z", number()}, {"w", number()}})}})},
      {"fields",
       {{"type", "array"},
        {"items",
         object("foxglove.PackedElementField",
                {{"name", {{"type", "string"}}}, {"offset", integer()}, {"type", integer()}})}}},
      {"data", {{"type", "string"}, {"contentEncoding", "base64"}}}};
}

json field(const char* name, int offset, int type) {
  return {{"name", name}, {"offset", offset}, {"type", type}};
}

// The header fields of a grid or a cloud at `position`, axis-aligned, in "world".
json header(uint64_t t, const Eigen::Vector3f& position) {
  return {{"timestamp", {{"sec", t / 1'000'000'000}, {"nsec", t % 1'000'000'000}}},
          {"frame_id", kWorldFrame},
          {"pose",
           {{"position", {{"x", position.x()}, {"y", position.y()}, {"z", position.z()}}},
            {"orientation", {{"x", 0}, {"y", 0}, {"z", 0}, {"w", 1}}}}}};
}

// `j` dumped with "data" added, holding `bytes` in base64, without copying the text once more.
std::string with_data(json j, std::span<const uint8_t> bytes) {
  std::string out = j.dump();
  out.pop_back();  // the closing brace
  out += R"(,"data":")";
  append_base64(bytes, &out);
  out += "\"}";
  return out;
}

}  // namespace

std::span<const SceneChannelDef> scene_channels() { return kChannels; }

std::string scene_schema_json(std::string_view schema) {
  json p = common_properties();
  if (schema == "foxglove.Grid") {
    p["column_count"] = integer();
    p["cell_size"] = object("foxglove.Vector2", {{"x", number()}, {"y", number()}});
    p["row_stride"] = integer();
    p["cell_stride"] = integer();
    return object("foxglove.Grid", p).dump();
  }
  if (schema == "foxglove.PointCloud") {
    p["point_stride"] = integer();
    return object("foxglove.PointCloud", p).dump();
  }
  throw core::InternalError("no scene schema named " + std::string(schema));
}

std::string map_json(uint64_t t, const MapLayer& m) {
  SKY_DEMAND(m.nx >= 0 && m.ny >= 0 &&
             m.occupancy.size() == static_cast<size_t>(m.nx) * static_cast<size_t>(m.ny));
  // The pose is the grid's corner: half a cell before the centre of cell (0, 0).
  const Eigen::Vector3f corner(m.origin.x() - m.cell / 2, m.origin.y() - m.cell / 2, m.z);
  json j = header(t, corner);
  j["column_count"] = m.nx;
  j["cell_size"] = {{"x", m.cell}, {"y", m.cell}};
  j["row_stride"] = m.nx;
  j["cell_stride"] = 1;
  j["fields"] = json::array({field("occupancy", 0, kUint8)});
  return with_data(std::move(j), m.occupancy);
}

std::string points_json(uint64_t t, std::span<const float> xyzrgb) {
  SKY_DEMAND(xyzrgb.size() % 6 == 0);
  const size_t n = xyzrgb.size() / 6;
  std::vector<uint8_t> bytes(n * kPointBytes);
  for (size_t i = 0; i < n; ++i) {
    const float* p = xyzrgb.data() + 6 * i;
    uint8_t* o = bytes.data() + kPointBytes * i;
    std::memcpy(o, p, 3 * sizeof(float));  // little-endian float32, as the host's
    for (int c = 0; c < 3; ++c)
      o[12 + c] = static_cast<uint8_t>(std::lround(255.f * std::clamp(p[3 + c], 0.f, 1.f)));
    o[15] = 255;
  }
  json j = header(t, Eigen::Vector3f::Zero());
  j["point_stride"] = kPointBytes;
  j["fields"] =
      json::array({field("x", 0, kFloat32), field("y", 4, kFloat32), field("z", 8, kFloat32),
                   field("red", 12, kUint8), field("green", 13, kUint8), field("blue", 14, kUint8),
                   field("alpha", 15, kUint8)});
  return with_data(std::move(j), bytes);
}

}  // namespace skytopia::server::foxglove
