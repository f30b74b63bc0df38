// What the browser draws of a scene, computed from a loaded scene: the top-down map with the
// occupancy grid it checks goals against, and the decimated point cloud of the 3D view.
//
//   render::TopDownMap map = render::render_top_down(scene, station::map_options(scene.spec));
//   std::string json = station::map_json(scene.spec, map, grid, "/api/scenes/indoor-01/map.jpg");
//   std::vector<float> xyzrgb = station::decimated_points(scene, 30000);
//   std::vector<Eigen::Vector2f> goals = station::largest_region_cells(json);  // a client's side
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/nav/occupancy_grid.h"
#include "engine/render/top_down_map.h"
#include "engine/scene/scene_folder.h"

namespace skytopia::server::station {

/// The longer side of the browser's map, in pixels at most.
inline constexpr int kMapMaxPixels = 1024;

/// 5 cm pixels, coarser for scenes wider than kMapMaxPixels of them.
render::MapOptions map_options(const scene::SceneSpec& spec);

/// The /api/scenes/{id}/map answer (PROTOCOL.md): bounds, altitude, the image's placement and
/// the grid's connected regions per cell (nav::connected_regions, -1 blocked, x fastest).
std::string map_json(const scene::SceneSpec& spec, const render::TopDownMap& map,
                     const nav::OccupancyGrid& grid, const std::string& image_url);

/// The centres of the free cells of the largest connected region of a map_json answer, row by
/// row from cell (0, 0): where a client may send a goal (and a start) that the server accepts.
std::vector<Eigen::Vector2f> largest_region_cells(const nlohmann::json& map);

/// At most `max_points` Gaussian centres, every k-th of the cloud, in the world frame, as
/// [x, y, z, r, g, b] floats with the SH DC colour clamped to 0..1.
std::vector<float> decimated_points(const scene::Scene& scene, size_t max_points);

}  // namespace skytopia::server::station
