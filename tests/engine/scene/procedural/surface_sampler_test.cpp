#include "engine/scene/procedural/surface_sampler.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstring>

#include "engine/scene/procedural/mesh_builder.h"
#include "tests/engine/scene/procedural/mesh_checks.h"

namespace skytopia::scene::procedural {
namespace {

using Eigen::Vector3f;

const Aabb kRoom{{0, 0, 0}, {4, 3, 2.5f}};

bool inside(const Vector3f& p, const Aabb& box, float tol) {
  return (p.array() >= box.min.array() - tol).all() && (p.array() <= box.max.array() + tol).all();
}

// A room shell around kRoom, and a crate on its floor.
MeshBuilder room_with_crate() {
  MeshBuilder b;
  const float t = 0.2f;
  b.add_box({-t, -t, -t}, {4 + t, 3 + t, 0}, 0);           // floor
  b.add_box({-t, -t, 2.5f}, {4 + t, 3 + t, 2.5f + t}, 0);  // ceiling
  b.add_box({-t, -t, 0}, {4 + t, 0, 2.5f}, 1);             // walls
  b.add_box({-t, 3, 0}, {4 + t, 3 + t, 2.5f}, 1);
  b.add_box({-t, 0, 0}, {0, 3, 2.5f}, 1);
  b.add_box({4, 0, 0}, {4 + t, 3, 2.5f}, 1);
  b.add_box({1, 1, 0}, {2, 2, 1}, 2);  // crate
  return b;
}

std::vector<Material> materials() {
  return {{TextureKind::kPlanks, {0.6f, 0.4f, 0.2f}, {0.2f, 0.1f, 0.1f}, 0.15f, 0.3f, 1},
          {TextureKind::kPlain, {0.8f, 0.8f, 0.8f}, {0.8f, 0.8f, 0.8f}, 2.f, 0.02f, 2},
          {TextureKind::kBrick, {0.6f, 0.3f, 0.2f}, {0.7f, 0.7f, 0.7f}, 0.25f, 0.3f, 3}};
}

TEST(VisiblePatches, KeepsOnlyWhatTheFlightVolumeSees) {
  const MeshBuilder b = room_with_crate();
  const auto patches = visible_patches(b.mesh(), kRoom);
  // Floor, ceiling and walls seen from inside (each clipped to the room), and five crate faces:
  // its bottom rests on the floor, facing out of the volume.
  const double expected = 2 * 4 * 3 + 2 * (4 + 3) * 2.5 + (1 + 4 * 1);
  EXPECT_NEAR(patch_area(patches), expected, 1e-3);
  for (const auto& p : patches) {
    for (const Vector3f& v : {p.a, p.b, p.c}) EXPECT_TRUE(inside(v, kRoom, 1e-3f));
  }
}

TEST(VisiblePatches, ClipsTrianglesThatCrossTheBounds) {
  CollisionMesh m;
  m.vertices = {{-1, -1, 1}, {3, -1, 1}, {-1, 3, 1}};  // a 8 m^2 triangle, normal +z
  m.triangles = {{0, 1, 2}};
  const Aabb box{{0, 0, 0}, {1, 1, 2}};
  EXPECT_NEAR(patch_area(visible_patches(m, box)), 1.0, 1e-5);  // the unit square
  m.triangles = {{0, 2, 1}};  // facing down: still seen, the box has space below z = 1
  EXPECT_NEAR(patch_area(visible_patches(m, box)), 1.0, 1e-5);
  m.vertices = {{-1, -1, 0}, {3, -1, 0}, {-1, 3, 0}};  // on the bottom face, facing down: hidden
  EXPECT_TRUE(visible_patches(m, box).empty());
}

TEST(SampleSurface, GaussiansLieFlatOnTheirTriangles) {
  const MeshBuilder b = room_with_crate();
  const auto patches = visible_patches(b.mesh(), kRoom);
  const auto mats = materials();
  std::vector<uint32_t> source;
  const size_t n = 10'000;
  const GaussianCloud g =
      sample_surface(patches, b.mesh(), b.triangle_material(), mats, n, 42, &source);
  ASSERT_EQ(g.size(), n);
  ASSERT_TRUE(g.consistent());
  EXPECT_EQ(g.sh_degree, 0);
  const float sigma = tangential_sigma(patch_area(patches), n);
  size_t off_colour = 0;
  for (size_t i = 0; i < n; ++i) {
    const auto& t = b.mesh().triangles[source[i]];
    const Vector3f& a = b.mesh().vertices[t[0]];
    const Vector3f& bv = b.mesh().vertices[t[1]];
    const Vector3f& c = b.mesh().vertices[t[2]];
    EXPECT_LT(testing::point_triangle_distance(g.positions[i], a, bv, c), 1e-4f);
    EXPECT_TRUE(inside(g.positions[i], kRoom, 1e-3f));
    const Eigen::Vector4f& r = g.rotations[i];  // w, x, y, z
    EXPECT_NEAR(r.norm(), 1.f, 1e-5f);
    EXPECT_GE(r[0], 0.f);
    // The local z axis is the outward normal; the normal scale is a tenth of the tangential ones.
    const Eigen::Quaternionf q(r[0], r[1], r[2], r[3]);
    const Vector3f normal = (bv - a).cross(c - a).normalized();
    EXPECT_NEAR((q * Vector3f::UnitZ() - normal).norm(), 0.f, 1e-4f);
    const Vector3f& s = g.scales[i];
    EXPECT_NEAR(s.z(), 0.1f * sigma, 1e-6f);
    EXPECT_NEAR(std::sqrt(s.x() * s.y()), sigma, 1e-5f);
    EXPECT_GE(g.opacities[i], 0.85f);
    EXPECT_LE(g.opacities[i], 1.f);
    // Colour is the material's texture averaged over four taps of the footprint. Recomputing the
    // taps from the stored rotation moves them by rounding, which can flip a tap across a brick
    // edge: allow a few such Gaussians.
    const Material& mat = mats[b.triangle_material()[source[i]]];
    const Vector3f a1 = 0.5f * s.x() * (q * Vector3f::UnitX());
    const Vector3f a2 = 0.5f * s.y() * (q * Vector3f::UnitY());
    const Vector3f& p = g.positions[i];
    const Vector3f rgb =
        0.25f * (shade(mat, p + a1 + a2, normal) + shade(mat, p + a1 - a2, normal) +
                 shade(mat, p - a1 + a2, normal) + shade(mat, p - a1 - a2, normal));
    for (int ch = 0; ch < 3; ++ch)
      off_colour += std::abs(g.sh_of(i)[ch] - rgb_to_sh_dc(rgb[ch])) > 1e-3f;
  }
  EXPECT_LT(off_colour, n / 100);
}

TEST(SampleSurface, DensityFollowsArea) {
  CollisionMesh m;
  m.vertices = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {2, 0, 1}, {5, 0, 1}, {2, 2, 1}};
  m.triangles = {{0, 1, 2}, {3, 4, 5}};  // areas 0.5 and 3
  const std::vector<uint16_t> tm = {0, 0};
  const Aabb box{{-1, -1, 0}, {6, 3, 2}};
  const auto patches = visible_patches(m, box);
  std::vector<uint32_t> source;
  const size_t n = 28'000;
  sample_surface(patches, m, tm, materials(), n, 7, &source);
  const size_t small = std::count(source.begin(), source.end(), 0u);
  // Expected 1/7 of the samples; the binomial standard deviation is ~59.
  EXPECT_NEAR(static_cast<double>(small), n / 7.0, 300.0);
}

TEST(SampleSurface, SameSeedSameBytes) {
  const MeshBuilder b = room_with_crate();
  const auto patches = visible_patches(b.mesh(), kRoom);
  auto run = [&](uint64_t seed) {
    return sample_surface(patches, b.mesh(), b.triangle_material(), materials(), 5000, seed);
  };
  const GaussianCloud a = run(1), c = run(1), d = run(2);
  ASSERT_EQ(a.size(), c.size());
  EXPECT_EQ(std::memcmp(a.positions.data(), c.positions.data(), a.size() * sizeof(Vector3f)), 0);
  EXPECT_EQ(std::memcmp(a.rotations.data(), c.rotations.data(), a.size() * sizeof(Eigen::Vector4f)),
            0);
  EXPECT_EQ(a.sh, c.sh);
  EXPECT_EQ(a.opacities, c.opacities);
  EXPECT_NE(a.positions, d.positions);
}

}  // namespace
}  // namespace skytopia::scene::procedural
