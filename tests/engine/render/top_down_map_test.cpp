// The top-down map: splats land where their world x, y says, the cut height hides ceilings, and
// the occupied cells of the flight band are tinted.
#include "engine/render/top_down_map.h"

#include <gtest/gtest.h>

#include "render_test_util.h"

namespace skytopia::render {
namespace {

using testing::single_gaussian;

// A 10 × 8 m scene: a green Gaussian at (2, 6) on the floor, a red one at (7, 2) at 1 m, a blue
// "ceiling" Gaussian over the red one at 4 m, and an SDF that is solid for x > 8 in the flight
// band.
scene::Scene small_scene() {
  scene::Scene s;
  s.spec.bounds = {{0.f, 0.f, 0.f}, {10.f, 8.f, 3.f}};
  s.spec.flight_z_min = 0.8f;
  s.spec.flight_z_max = 2.f;
  s.gaussians = single_gaussian({2.f, 6.f, 0.f}, 0.3f, 0.95f, {0.f, 1.f, 0.f});
  s.gaussians.append(single_gaussian({7.f, 2.f, 1.f}, 0.3f, 0.95f, {1.f, 0.f, 0.f}));
  s.gaussians.append(single_gaussian({7.f, 2.f, 4.f}, 0.6f, 0.99f, {0.f, 0.f, 1.f}));
  const float voxel = 0.5f;
  const Eigen::Vector3i dims(21, 17, 9);
  std::vector<float> values;
  for (int k = 0; k < dims.z(); ++k) {
    for (int j = 0; j < dims.y(); ++j) {
      for (int i = 0; i < dims.x(); ++i) values.push_back(8.f - voxel * static_cast<float>(i));
    }
  }
  s.sdf = scene::Sdf({0.f, 0.f, 0.f}, voxel, dims, std::move(values));
  return s;
}

const uint8_t* pixel_at(const TopDownMap& map, float x, float y) {
  const int u = static_cast<int>(std::lround((x - map.north_west.x()) / map.metres_per_pixel));
  const int v = static_cast<int>(std::lround((map.north_west.y() - y) / map.metres_per_pixel));
  EXPECT_TRUE(map.world_xy(static_cast<float>(u), static_cast<float>(v))
                  .isApprox(Eigen::Vector2f(x, y), 0.05f));
  return &map.image.rgb[(static_cast<size_t>(v) * map.image.width + u) * 3];
}

TEST(TopDownMap, SplatsLandAtTheirWorldPositionWithNorthUp) {
  const TopDownMap map =
      render_top_down(small_scene(), {.metres_per_pixel = 0.1f, .occupancy = false});
  EXPECT_EQ(map.image.width, 100);
  EXPECT_EQ(map.image.height, 80);
  const uint8_t* green = pixel_at(map, 2.f, 6.f);
  EXPECT_GT(green[1], 200);
  EXPECT_LT(green[0], 30);
  // The blue Gaussian at 4 m is above the cut (flight band top + 0.5 m), so the red one shows.
  const uint8_t* red = pixel_at(map, 7.f, 2.f);
  EXPECT_GT(red[0], 200);
  EXPECT_LT(red[2], 30);
  const uint8_t* empty = pixel_at(map, 5.f, 4.f);
  EXPECT_EQ(empty[0] + empty[1] + empty[2], 0);
}

TEST(TopDownMap, CutHeightAndOccupancyOverlay) {
  MapOptions o;
  o.metres_per_pixel = 0.1f;
  o.cut_height = 10.f;  // keep the ceiling
  const TopDownMap map = render_top_down(small_scene(), o);
  EXPECT_GT(pixel_at(map, 7.f, 2.f)[2], 200);  // now the blue ceiling hides the red one
  // x > 8 is solid in the flight band: tinted red; x < 8 is free: untouched.
  const uint8_t* solid = pixel_at(map, 9.f, 4.f);
  EXPECT_GT(solid[0], 100);
  EXPECT_LT(solid[1], 30);
  EXPECT_EQ(pixel_at(map, 5.f, 4.f)[0], 0);
  EXPECT_EQ(pixel_at(map, 7.9f, 4.f)[0], 0);
}

}  // namespace
}  // namespace skytopia::render
