// A flight map as a picture a person can read: what `eval --pictures` writes beside each
// episode of an agent that keeps a map (map-depth, map-mono).
//
//   render::Frame picture = nav::map_picture(map, track, plan);   // north up, 3 px a cell
//   render::write_png(picture, "episode.png");
//
// Unseen cells are mid grey, cells seen through are light, occupied ones dark. The drone's track
// is blue, its last plan orange, and the goal (the map's origin) a green square. The picture is
// cropped to what was seen, the track and the goal, with a margin of a metre.
#pragma once

#include <optional>
#include <vector>

#include "engine/nav/flight_map.h"
#include "engine/nav/planner.h"
#include "engine/render/frame.h"

namespace skytopia::nav {

render::Frame map_picture(const FlightMap& map, const std::vector<Eigen::Vector2f>& track,
                          const std::optional<Path>& plan, int pixels_per_cell = 3);

}  // namespace skytopia::nav
