#include "engine/scene/procedural/mesh_builder.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "tests/engine/scene/procedural/mesh_checks.h"

namespace skytopia::scene::procedural {
namespace {

using Eigen::Vector3f;
using testing::is_closed;
using testing::signed_volume;

constexpr double kPi = 3.14159265358979;

// Every face normal points away from `centre`: right for convex and star-shaped solids.
void expect_faces_point_away(const CollisionMesh& m, const Vector3f& centre) {
  for (const auto& t : m.triangles) {
    const Vector3f& a = m.vertices[t[0]];
    const Vector3f n = (m.vertices[t[1]] - a).cross(m.vertices[t[2]] - a);
    const Vector3f centroid = (a + m.vertices[t[1]] + m.vertices[t[2]]) / 3.f;
    EXPECT_GT(n.dot(centroid - centre), 0.f);
  }
}

TEST(MeshBuilder, BoxIsClosedOutwardWithItsVolume) {
  MeshBuilder b;
  EXPECT_EQ(b.add_box({0, 0, 0}, {2, 3, 4}, 5), 0u);
  const CollisionMesh& m = b.mesh();
  ASSERT_EQ(m.triangle_count(), 12u);
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_TRUE(is_closed(m));
  EXPECT_NEAR(signed_volume(m), 24.0, 1e-4);
  EXPECT_NEAR(m.area(), 2 * (6 + 8 + 12), 1e-4);
  expect_faces_point_away(m, {1, 1.5f, 2});
  for (uint16_t mat : b.triangle_material()) EXPECT_EQ(mat, 5);
  EXPECT_NO_THROW(m.validate("box"));
}

TEST(MeshBuilder, OrientedAndYawedBoxes) {
  MeshBuilder b;
  const Eigen::Matrix3f r =
      Eigen::AngleAxisf(0.7f, Vector3f(1, 2, 3).normalized()).toRotationMatrix();
  b.add_oriented_box({1, -2, 3}, {0.5f, 1.f, 1.5f}, r, 0);
  EXPECT_TRUE(is_closed(b.mesh()));
  EXPECT_NEAR(signed_volume(b.mesh()), 6.0, 1e-4);
  expect_faces_point_away(b.mesh(), {1, -2, 3});

  MeshBuilder y;
  y.add_yawed_box({0, 0, 0.5f}, {2.f, 1.f, 0.5f}, 0.3f, 0);
  EXPECT_TRUE(is_closed(y.mesh()));
  EXPECT_NEAR(signed_volume(y.mesh()), 8.0, 1e-4);
  // Yaw keeps the box level.
  EXPECT_NEAR(y.mesh().bounds().min.z(), 0.f, 1e-6);
  EXPECT_NEAR(y.mesh().bounds().max.z(), 1.f, 1e-6);
}

TEST(MeshBuilder, PrismVerticalAndTilted) {
  for (const Vector3f& top : {Vector3f(0, 0, 2), Vector3f(1, 1, 1), Vector3f(3, 0, 0)}) {
    MeshBuilder b;
    b.add_prism({0, 0, 0}, top, 0.5f, 8, 0);
    EXPECT_TRUE(is_closed(b.mesh()));
    const double h = top.norm();
    const double expected = 0.5 * 8 * 0.25 * std::sin(2 * kPi / 8) * h;
    EXPECT_NEAR(signed_volume(b.mesh()), expected, 1e-4 * expected);
    expect_faces_point_away(b.mesh(), 0.5f * top);
  }
}

TEST(MeshBuilder, TrunkIsClosedAndTapered) {
  core::Rng rng(3);
  TrunkShape s;
  s.base = {1, 2, 0};
  s.length = 6.f;
  s.radius_base = 0.3f;
  s.radius_top = 0.15f;
  s.wobble = 0.05f;
  MeshBuilder b;
  b.add_trunk(s, rng, 0);
  const CollisionMesh& m = b.mesh();
  EXPECT_TRUE(is_closed(m));
  EXPECT_EQ(m.triangle_count(), static_cast<size_t>(2 * s.sides * (s.rings + 1)));
  // Between a cylinder of the top radius and one of the flared base radius.
  const double v = signed_volume(m);
  EXPECT_GT(v, kPi * 0.15 * 0.15 * 6 * 0.8);
  EXPECT_LT(v, kPi * 0.4 * 0.4 * 6);
  EXPECT_NEAR(m.bounds().min.z(), 0.f, 0.05f);
  EXPECT_NEAR(m.bounds().max.z(), 6.f, 0.05f);

  // Lying down (a fallen log) works as well, and the shape follows the seed.
  TrunkShape log = s;
  log.axis = Vector3f(1, 1, 0).normalized();
  core::Rng r1(9), r2(9);
  MeshBuilder b1, b2;
  b1.add_trunk(log, r1, 0);
  b2.add_trunk(log, r2, 0);
  EXPECT_TRUE(is_closed(b1.mesh()));
  EXPECT_GT(signed_volume(b1.mesh()), 0.0);
  EXPECT_EQ(b1.mesh().vertices, b2.mesh().vertices);
}

TEST(MeshBuilder, BlobIsAnEllipsoidWithoutLumps) {
  core::Rng rng(1);
  MeshBuilder b;
  b.add_blob({0, 0, 1}, {1.f, 0.5f, 0.8f}, 0.f, rng, 0, 16, 24);
  EXPECT_TRUE(is_closed(b.mesh()));
  const double exact = 4.0 / 3.0 * kPi * 1.0 * 0.5 * 0.8;
  EXPECT_NEAR(signed_volume(b.mesh()), exact, 0.05 * exact);
  expect_faces_point_away(b.mesh(), {0, 0, 1});
}

TEST(MeshBuilder, LumpyBlobsStayClosedAndStarShaped) {
  for (uint64_t seed = 0; seed < 20; ++seed) {
    core::Rng rng(seed);
    MeshBuilder b;
    b.add_blob({1, 1, 1}, {0.6f, 0.6f, 0.4f}, 0.4f, rng, 0);
    EXPECT_TRUE(is_closed(b.mesh()));
    EXPECT_GT(signed_volume(b.mesh()), 0.0);
    expect_faces_point_away(b.mesh(), {1, 1, 1});
  }
}

TEST(MeshBuilder, LabelSolidsRecoversEachAddCall) {
  core::Rng rng(2);
  MeshBuilder b;
  b.add_box({0, 0, 0}, {1, 1, 1}, 0);
  b.add_box({0.5f, 0.5f, 0.5f}, {2, 2, 2}, 1);  // overlaps the first: still its own solid
  b.add_prism({5, 5, 0}, {5, 5, 1}, 0.2f, 6, 2);
  b.add_blob({9, 0, 0}, {1, 1, 1}, 0.2f, rng, 3);
  EXPECT_EQ(b.solid_count(), 4u);
  uint32_t n = 0;
  const std::vector<uint32_t> label = label_solids(b.mesh(), &n);
  EXPECT_EQ(n, 4u);
  EXPECT_EQ(label[0], 0u);
  EXPECT_EQ(label[8], 1u);
  EXPECT_EQ(label[16], 2u);
  EXPECT_EQ(label.back(), 3u);
  // A vertex no triangle uses gets no solid.
  CollisionMesh m = b.mesh();
  m.vertices.push_back({0, 0, 0});
  EXPECT_EQ(label_solids(m, &n).back(), kNoSolid);
}

TEST(MeshBuilder, TangentFrameIsRightHanded) {
  for (const Vector3f& axis : {Vector3f(0, 0, 1), Vector3f(1, 0, 0), Vector3f(0, -1, 0),
                               Vector3f(1, 2, -3).normalized()}) {
    Vector3f u, v;
    tangent_frame(axis, &u, &v);
    EXPECT_NEAR(u.norm(), 1.f, 1e-6);
    EXPECT_NEAR(v.norm(), 1.f, 1e-6);
    EXPECT_NEAR(u.dot(axis), 0.f, 1e-6);
    EXPECT_NEAR(v.dot(axis), 0.f, 1e-6);
    EXPECT_NEAR((u.cross(v) - axis).norm(), 0.f, 1e-6);
  }
  Vector3f u, v;
  tangent_frame({0, 0, 1}, &u, &v);
  EXPECT_EQ(u, Vector3f(1, 0, 0));
}

}  // namespace
}  // namespace skytopia::scene::procedural
