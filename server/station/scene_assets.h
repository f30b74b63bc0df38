// What the browser draws of a scene, computed from a loaded scene: the top-down map with the
// occupancy grid it checks goals against, and the decimated point cloud of the 3D view.
//
//   render::TopDownMap map = render::render_top_down(scene, station::map_options(scene.spec));
//   std::string json = station::map_json(scene.spec, map, grid, "/api/scenes/indoor-01/map.jpg");
//   std::vector<float> xyzrgb = station::decimated_points(scene, 30000);
#pragma once

#include <cstddef>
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

/// At most `max_points` Gaussian centres, every k-th of the cloud, in the world frame, as
/// [x, y, z, r, g, b] floats with the SH DC colour clamped to 0..1.
std::vector<float> decimated_points(const scene::Scene& scene, size_t max_points);

}  // namespace skytopia::server::station
