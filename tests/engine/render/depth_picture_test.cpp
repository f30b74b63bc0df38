// Depth pictures: nearer is brighter, nothing drawn is black; side_by_side keeps each frame's
// pixels in its own column band at the first frame's height.
#include "engine/render/depth_picture.h"

#include <gtest/gtest.h>

#include "engine/core/error.h"

namespace skytopia::render {
namespace {

int brightness(const Frame& f, size_t p) {
  return f.rgb[p * 3] + f.rgb[p * 3 + 1] + f.rgb[p * 3 + 2];
}

TEST(DepthPicture, NearerIsBrighterAndTheSkyIsBlack) {
  Frame d = Frame::sized(6, 1, true, false);
  d.depth = {0.3f, 1.f, 3.f, 8.f, 30.f, 0.f};
  const Frame p = depth_picture(d);
  ASSERT_EQ(p.width, 6);
  for (size_t i = 0; i + 2 < 6; ++i) EXPECT_GT(brightness(p, i), brightness(p, i + 1)) << i;
  EXPECT_EQ(brightness(p, 5), 0);
  EXPECT_EQ(p.rgb[4 * 3 + 2], 60);  // at `far` and beyond: the last stop
  EXPECT_THROW(depth_picture(Frame::sized(2, 2, false, false)), core::InternalError);
}

TEST(DepthPicture, SideBySideScalesEachFrameToTheFirstsHeight) {
  Frame a = Frame::sized(2, 2, false, false), b = Frame::sized(1, 1, false, false);
  for (uint8_t& c : a.rgb) c = 10;
  b.rgb = {200, 100, 50};
  const Frame row = side_by_side({&a, &b});
  ASSERT_EQ(row.width, 4);
  ASSERT_EQ(row.height, 2);
  for (int v = 0; v < 2; ++v)
    for (int u = 0; u < 4; ++u) {
      const uint8_t* p = &row.rgb[(v * 4 + u) * 3];
      EXPECT_EQ(p[0], u < 2 ? 10 : 200) << u << "," << v;
      EXPECT_EQ(p[2], u < 2 ? 10 : 50) << u << "," << v;
    }
}

}  // namespace
}  // namespace skytopia::render
