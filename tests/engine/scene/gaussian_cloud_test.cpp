#include "engine/scene/gaussian_cloud.h"

#include <gtest/gtest.h>

namespace skytopia::scene {
namespace {

TEST(GaussianCloud, ResizeKeepsArraysConsistent) {
  GaussianCloud cloud;
  cloud.sh_degree = 3;
  cloud.resize(5);
  EXPECT_TRUE(cloud.consistent());
  EXPECT_EQ(cloud.sh.size(), 5u * 16u * 3u);
  EXPECT_EQ(cloud.rotations[4], Eigen::Vector4f(1, 0, 0, 0));
  cloud.opacities.pop_back();
  EXPECT_FALSE(cloud.consistent());
}

TEST(GaussianCloud, AppendAndBounds) {
  GaussianCloud a;
  a.resize(1);
  a.positions[0] = {1, 2, 3};
  GaussianCloud b;
  b.resize(2);
  b.positions[0] = {-1, 0, 5};
  b.positions[1] = {0, 4, 0};
  a.append(b);
  ASSERT_EQ(a.size(), 3u);
  EXPECT_TRUE(a.consistent());
  const Aabb box = a.bounds();
  EXPECT_EQ(box.min, Eigen::Vector3f(-1, 0, 0));
  EXPECT_EQ(box.max, Eigen::Vector3f(1, 4, 5));
}

TEST(GaussianCloud, ShDcRoundTrip) {
  EXPECT_NEAR(0.5f + kShC0 * rgb_to_sh_dc(0.8f), 0.8f, 1e-6f);
  EXPECT_FLOAT_EQ(rgb_to_sh_dc(0.5f), 0.f);
}

}  // namespace
}  // namespace skytopia::scene
