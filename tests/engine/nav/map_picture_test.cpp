// The flight map's picture: cropped to what was seen, north up, each kind of cell in its colour.
#include "engine/nav/map_picture.h"

#include <gtest/gtest.h>

namespace skytopia::nav {
namespace {

// The colour of the centre pixel of the cell `x_cell` from the picture's left, `y_cell` from its
// top.
std::array<uint8_t, 3> colour(const render::Frame& f, int x_cell, int y_cell, int scale) {
  const size_t p =
      static_cast<size_t>(y_cell * scale + scale / 2) * f.width + x_cell * scale + scale / 2;
  return {f.rgb[3 * p], f.rgb[3 * p + 1], f.rgb[3 * p + 2]};
}

TEST(MapPicture, ShowsTheSeenCellsTheTrackThePlanAndTheGoalNorthUp) {
  FlightMap map({0, 0}, 10.f);  // 0.2 m cells, 101 a side
  // A wall 2 m ahead of a drone 4 m west of the goal, facing east, seen over a field of view it
  // fills, so the rays stop at it.
  std::vector<Eigen::Vector2f> wall;
  for (float y = -0.45f; y <= 0.451f; y += 0.05f) wall.push_back({2.f, y});
  map.add_view(wall, {-4, 0}, 0.f, 0.2f);
  const std::vector<Eigen::Vector2f> track = {{-4, 0}, {-4, 1}};
  const Path plan{{{-4, 1}, {0, 1}, {0, 0}}, 5.f};
  const int scale = 3;
  const render::Frame f = map_picture(map, track, plan, scale);
  // The window: x from the track's -4 m to the goal's 0, y from the wall's lowest cell (centred
  // at -0.4) to the track's 1, each widened by a metre.
  const Eigen::Vector2i lo = map.cell_of({-5.f, -1.4f}), hi = map.cell_of({1.f, 2.f});
  ASSERT_EQ(f.width, (hi.x() - lo.x() + 1) * scale);
  ASSERT_EQ(f.height, (hi.y() - lo.y() + 1) * scale);
  const auto at = [&](float x, float y) {
    const Eigen::Vector2i c = map.cell_of({x, y});
    return colour(f, c.x() - lo.x(), hi.y() - c.y(), scale);
  };
  EXPECT_EQ(at(-2.f, 0.f), (std::array<uint8_t, 3>{30, 30, 36}));      // the wall
  EXPECT_EQ(at(-3.f, 0.f), (std::array<uint8_t, 3>{235, 235, 228}));   // seen through
  EXPECT_EQ(at(0.5f, -1.f), (std::array<uint8_t, 3>{128, 128, 128}));  // never seen
  EXPECT_EQ(at(0.f, 0.f), (std::array<uint8_t, 3>{30, 170, 60}));      // the goal
  EXPECT_EQ(at(-4.f, 0.6f), (std::array<uint8_t, 3>{40, 110, 230}));   // the track
  EXPECT_EQ(at(-2.f, 1.f), (std::array<uint8_t, 3>{245, 140, 20}));    // the plan
}

}  // namespace
}  // namespace skytopia::nav
