// The scene seen from straight above: an orthographic splat render of the Gaussians below a cut
// height (so ceilings and canopies do not hide the floor), with the occupied cells of the flight
// band tinted. The browser's map and the `skytopia scene map` command use it.
//
//   render::TopDownMap map = render::render_top_down(scene, {.metres_per_pixel = 0.05f});
//   Eigen::Vector2f xy = map.world_xy(u, v);   // pixel centre to world x, y
//
// North (+y) is up and east (+x) is right. Pixel (0, 0) is the north-west corner of the bounds.
#pragma once

#include <Eigen/Core>

#include "engine/render/frame.h"
#include "engine/scene/scene_folder.h"

namespace skytopia::render {

struct MapOptions {
  float metres_per_pixel = 0.05f;
  /// Gaussians above this world z are left out; NaN means 0.5 m above the flight band.
  float cut_height = std::numeric_limits<float>::quiet_NaN();
  bool occupancy = true;  ///< tint where the SDF is ≤ 0 anywhere in the flight band (needs the SDF)
  int max_size = 4096;    ///< the longer side is kept at or below this many pixels
};

struct TopDownMap {
  Frame image;
  Eigen::Vector2f north_west = Eigen::Vector2f::Zero();  ///< world x, y of pixel (0, 0)'s centre
  float metres_per_pixel = 0.05f;

  Eigen::Vector2f world_xy(float u, float v) const {
    return {north_west.x() + u * metres_per_pixel, north_west.y() - v * metres_per_pixel};
  }
};

/// Needs scene.gaussians, and scene.sdf when options.occupancy is set.
TopDownMap render_top_down(const scene::Scene& scene, const MapOptions& options = {});

}  // namespace skytopia::render
