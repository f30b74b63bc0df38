// check_contact against distance fields written inline: a floor plane and a solid ball.
#include "engine/physics/contact.h"

#include <gtest/gtest.h>

#include <functional>
#include <vector>

namespace skytopia::physics {
namespace {

constexpr float kRadius = 0.1f;

// Samples `distance` on the nodes of a dims grid from `origin`, x fastest.
scene::Sdf sample(const Eigen::Vector3f& origin, float voxel, const Eigen::Vector3i& dims,
                  const std::function<float(const Eigen::Vector3f&)>& distance) {
  std::vector<float> values;
  values.reserve(static_cast<size_t>(dims.prod()));
  for (int k = 0; k < dims.z(); ++k)
    for (int j = 0; j < dims.y(); ++j)
      for (int i = 0; i < dims.x(); ++i)
        values.push_back(
            distance(origin + voxel * Eigen::Vector3f(static_cast<float>(i), static_cast<float>(j),
                                                      static_cast<float>(k))));
  return scene::Sdf(origin, voxel, dims, std::move(values));
}

// Solid below z = 0 on a 2 m cube grid; a linear field, so trilinear lookups are exact.
scene::Sdf floor_sdf() {
  return sample({0.f, 0.f, -0.5f}, 0.1f, {21, 21, 26},
                [](const Eigen::Vector3f& p) { return p.z(); });
}

const scene::Aabb kBounds{{0.f, 0.f, -0.5f}, {2.f, 2.f, 2.f}};

TEST(ContactTest, CollisionWhenCloserThanRadius) {
  const scene::Sdf sdf = floor_sdf();
  EXPECT_EQ(check_contact(sdf, kBounds, {1.f, 1.f, 0.099f}, kRadius), Contact::kCollision);
  EXPECT_EQ(check_contact(sdf, kBounds, {0.33f, 1.71f, 0.05f}, kRadius), Contact::kCollision);
  EXPECT_EQ(check_contact(sdf, kBounds, {1.f, 1.f, -0.2f}, kRadius), Contact::kCollision)
      << "centre inside the solid";
}

TEST(ContactTest, NoneWhenFartherThanRadius) {
  const scene::Sdf sdf = floor_sdf();
  EXPECT_EQ(check_contact(sdf, kBounds, {1.f, 1.f, 0.101f}, kRadius), Contact::kNone);
  EXPECT_EQ(check_contact(sdf, kBounds, {0.27f, 1.93f, 1.5f}, kRadius), Contact::kNone);
  // The same point collides for a bigger body.
  EXPECT_EQ(check_contact(sdf, kBounds, {1.f, 1.f, 0.15f}, 0.2f), Contact::kCollision);
}

TEST(ContactTest, OutOfBoundsOutsideTheBox) {
  const scene::Sdf sdf = floor_sdf();
  EXPECT_EQ(check_contact(sdf, kBounds, {2.5f, 1.f, 1.f}, kRadius), Contact::kOutOfBounds);
  EXPECT_EQ(check_contact(sdf, kBounds, {1.f, -0.01f, 1.f}, kRadius), Contact::kOutOfBounds);
  EXPECT_EQ(check_contact(sdf, kBounds, {1.f, 1.f, 2.3f}, kRadius), Contact::kOutOfBounds);
  EXPECT_EQ(check_contact(sdf, kBounds, {2.f, 2.f, 2.f}, kRadius), Contact::kNone)
      << "the bounds are closed";
}

TEST(ContactTest, CollisionWinsOverOutOfBounds) {
  const scene::Sdf sdf = floor_sdf();
  // Bounds tighter than the grid, so a point can be near the floor and outside at once.
  const scene::Aabb tight{{0.5f, 0.5f, 0.f}, {1.5f, 1.5f, 1.5f}};
  const Eigen::Vector3f p(0.2f, 1.f, 0.05f);
  ASSERT_FALSE(tight.contains(p));
  EXPECT_EQ(check_contact(sdf, tight, p, kRadius), Contact::kCollision);
  EXPECT_EQ(check_contact(sdf, tight, {0.2f, 1.f, 0.5f}, kRadius), Contact::kOutOfBounds);
}

TEST(ContactTest, SolidBallSampledOnAGrid) {
  const Eigen::Vector3f centre(1.f, 1.f, 1.f);
  const float ball = 0.5f;
  const scene::Sdf sdf =
      sample({0.f, 0.f, 0.f}, 0.05f, {41, 41, 41},
             [&](const Eigen::Vector3f& p) { return (p - centre).norm() - ball; });
  // Along a diagonal direction, so the lookups fall between grid nodes. The trilinear error of
  // a sphere's distance at 5 cm voxels is well below the 2 cm margins used here.
  const Eigen::Vector3f dir = Eigen::Vector3f(1.f, 0.6f, -0.3f).normalized();
  EXPECT_EQ(check_contact(sdf, kBounds, centre + (ball + 0.08f) * dir, kRadius),
            Contact::kCollision);
  EXPECT_EQ(check_contact(sdf, kBounds, centre + (ball + 0.12f) * dir, kRadius), Contact::kNone);
  EXPECT_EQ(check_contact(sdf, kBounds, centre, kRadius), Contact::kCollision);
  EXPECT_EQ(check_contact(sdf, kBounds, {0.1f, 0.1f, 0.1f}, kRadius), Contact::kNone);
}

}  // namespace
}  // namespace skytopia::physics
