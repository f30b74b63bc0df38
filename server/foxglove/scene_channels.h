// The scene a flight is in, as Foxglove's 3D panel draws it: the occupancy grid the station checks
// goals against as a foxglove.Grid on /map, and the decimated Gaussian centres the browser's 3D
// view shows as a foxglove.PointCloud on /points. Live only (the station's Foxglove endpoint):
// both are sent when a flight starts and to each later subscriber.
//
//   for (const foxglove::SceneChannelDef& c : foxglove::scene_channels()) ...
//   std::string grid = foxglove::map_json(t, {.origin = ..., .cell = 0.1f, .nx = 80, ...});
//   std::string cloud = foxglove::points_json(t, station::decimated_points(scene, 30000));
//
// Schemas are JSON Schemas and messages JSON, as flight_channels.h's; bytes are base64. The grid
// has one uint8 field "occupancy" per cell (0 free, 100 blocked: ROS's convention), x fastest from
// the cell at the pose; the cloud has float32 x, y, z and uint8 red, green, blue, alpha fields in
// 16-byte points, all in "world".
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace skytopia::server::foxglove {

enum class SceneChannelKind { kMap, kPoints };
inline constexpr size_t kSceneChannelKinds = 2;

struct SceneChannelDef {
  SceneChannelKind kind;
  std::string_view topic;
  std::string_view schema;  ///< a name scene_schema_json knows
  std::string_view what;
};

/// The scene's channels, in the order of SceneChannelKind.
std::span<const SceneChannelDef> scene_channels();
/// The JSON Schema text of foxglove.Grid or foxglove.PointCloud; core::InternalError otherwise.
std::string scene_schema_json(std::string_view schema);

/// A 2D grid of cells in the world's x-y plane at height z.
struct MapLayer {
  Eigen::Vector2f origin = Eigen::Vector2f::Zero();  ///< the centre of cell (0, 0)
  float cell = 0.1f;                                 ///< metres
  int nx = 0, ny = 0;
  float z = 0.f;
  std::vector<uint8_t> occupancy;  ///< nx * ny values, x fastest: 0 free, 100 blocked
};

/// foxglove.Grid of the layer; SKY_DEMAND that occupancy has nx * ny values.
std::string map_json(uint64_t log_time, const MapLayer& map);
/// foxglove.PointCloud of [x, y, z, r, g, b] floats (colours 0..1, clamped); SKY_DEMAND a
/// multiple of 6 values.
std::string points_json(uint64_t log_time, std::span<const float> xyzrgb);

}  // namespace skytopia::server::foxglove
