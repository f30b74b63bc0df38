// The SDF builders against brute force: exact point-triangle distance and analytic inside tests.
#include "engine/scene/sdf.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "engine/core/error.h"
#include "engine/core/rng.h"
#include "engine/scene/sdf_builder.h"
#include "engine/scene/triangle_distance.h"

namespace skytopia::scene {
namespace {

// A closed box with outward, counter-clockwise faces, optionally rotated about z.
struct Box {
  Eigen::Vector3f center, half;
  float yaw = 0.f;
  Eigen::Matrix3f rotation() const {
    return Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  }
  bool contains(const Eigen::Vector3f& p) const {
    const Eigen::Vector3f local = rotation().transpose() * (p - center);
    return (local.cwiseAbs().array() < half.array()).all();
  }
};

void add_box(const Box& box, CollisionMesh* mesh) {
  const auto base = static_cast<uint32_t>(mesh->vertices.size());
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3f s((c & 1) ? 1.f : -1.f, (c & 2) ? 1.f : -1.f, (c & 4) ? 1.f : -1.f);
    mesh->vertices.push_back(box.center + box.rotation() * s.cwiseProduct(box.half));
  }
  // Quads as corner indices, counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh->triangles.push_back({base + q[0], base + q[1], base + q[2]});
    mesh->triangles.push_back({base + q[0], base + q[2], base + q[3]});
  }
}

float brute_force(const CollisionMesh& mesh, const std::vector<Box>& boxes,
                  const Eigen::Vector3f& p) {
  float d = std::numeric_limits<float>::infinity();
  for (const auto& t : mesh.triangles)
    d = std::min(d, point_triangle_distance(p, mesh.vertices[t[0]], mesh.vertices[t[1]],
                                            mesh.vertices[t[2]]));
  for (const auto& b : boxes)
    if (b.contains(p)) return -d;
  return d;
}

TEST(TriangleDistance, RegionsOfTheTriangle) {
  const Eigen::Vector3f a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_FLOAT_EQ(point_triangle_distance({0.2f, 0.2f, 0.5f}, a, b, c), 0.5f);       // face
  EXPECT_FLOAT_EQ(point_triangle_distance({-1, -1, 0}, a, b, c), std::sqrt(2.f));    // vertex a
  EXPECT_FLOAT_EQ(point_triangle_distance({0.5f, -2, 0}, a, b, c), 2.f);             // edge ab
  EXPECT_NEAR(point_triangle_distance({1, 1, 0}, a, b, c), std::sqrt(0.5f), 1e-6f);  // edge bc
}

TEST(SdfFromMesh, OverlappingAndRotatedBoxesWithinOneVoxelDiagonal) {
  const std::vector<Box> boxes = {
      {{0, 0, -0.25f}, {4, 4, 0.25f}},           // floor slab
      {{1, 1, 1}, {0.5f, 0.5f, 1}},              // pillar standing on it (overlaps the floor)
      {{1.3f, 1.2f, 1.5f}, {0.6f, 0.3f, 0.3f}},  // overlapping the pillar
      {{-1.5f, 0.5f, 0.8f}, {0.7f, 0.2f, 0.8f}, 0.6f},  // rotated: slanted faces
      {{-1, -2, 0.5f}, {0.03f, 0.03f, 0.5f}},           // a pole thinner than a voxel
  };
  CollisionMesh mesh;
  for (const auto& b : boxes) add_box(b, &mesh);
  const Aabb region{{-3, -3, -0.5f}, {3, 3, 2.5f}};
  const Sdf sdf = sdf_from_mesh(mesh, region);
  ASSERT_FALSE(sdf.empty());
  const float diagonal = std::sqrt(3.f) * sdf.voxel();

  core::Rng rng(5);
  float worst = 0.f;
  double sum = 0.0;
  const int samples = 3000;
  for (int s = 0; s < samples; ++s) {
    const Eigen::Vector3f p(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-0.5f, 2.5f));
    const float err = std::abs(sdf.value(p) - brute_force(mesh, boxes, p));
    worst = std::max(worst, err);
    sum += err;
    ASSERT_LE(err, diagonal) << "at " << p.transpose();
  }
  std::printf("SDF error vs brute force: mean %.4f m, max %.4f m (voxel diagonal %.4f m)\n",
              sum / samples, worst, diagonal);
  // Collision semantics: the thin pole must still read as within a body radius of the drone.
  EXPECT_LT(sdf.value({-1, -2, 0.5f}), 0.1f);
  EXPECT_GT(sdf.value({0, 0, 1.5f}), 0.5f);
  // Inside a union the faces of overlapping solids still count as surface (so does brute force);
  // outside it they can never be nearest, so clearances stay exact.
  EXPECT_LT(sdf.value({1, 1, 1}), -0.15f);
}

TEST(SdfFromMesh, HollowRoomIsFreeInside) {
  std::vector<Box> walls = {
      {{0, 0, -0.1f}, {3.2f, 3.2f, 0.1f}},   {{0, 0, 3.1f}, {3.2f, 3.2f, 0.1f}},
      {{3.1f, 0, 1.5f}, {0.1f, 3.2f, 1.6f}}, {{-3.1f, 0, 1.5f}, {0.1f, 3.2f, 1.6f}},
      {{0, 3.1f, 1.5f}, {3.2f, 0.1f, 1.6f}}, {{0, -3.1f, 1.5f}, {3.2f, 0.1f, 1.6f}}};
  CollisionMesh mesh;
  for (const auto& b : walls) add_box(b, &mesh);
  const Sdf sdf = sdf_from_mesh(mesh, {{-3.2f, -3.2f, -0.2f}, {3.2f, 3.2f, 3.2f}});
  EXPECT_NEAR(sdf.value({0, 0, 1.5f}), 1.5f, 0.1f);
  EXPECT_NEAR(sdf.value({2.0f, 0, 1.5f}), 1.0f, 0.1f);
  EXPECT_LT(sdf.value({3.1f, 0, 1.5f}), 0.f);
  // Gradient points away from the nearest wall.
  const Eigen::Vector3f g = sdf.gradient({2.5f, 0.f, 1.5f});
  EXPECT_LT(g.x(), -0.8f);
  EXPECT_NEAR(g.norm(), 1.f, 0.2f);
}

TEST(Sdf, GradientMatchesFiniteDifferences) {
  CollisionMesh mesh;
  add_box({{0, 0, 0}, {0.5f, 0.7f, 0.4f}, 0.3f}, &mesh);
  const Sdf sdf = sdf_from_mesh(mesh, {{-1.5f, -1.5f, -1.5f}, {1.5f, 1.5f, 1.5f}});
  core::Rng rng(2);
  for (int s = 0; s < 200; ++s) {
    const Eigen::Vector3f p(rng.uniform(-1.4f, 1.4f), rng.uniform(-1.4f, 1.4f),
                            rng.uniform(-1.4f, 1.4f));
    const Eigen::Vector3f g = sdf.gradient(p);
    const float e = 1e-3f;
    for (int a = 0; a < 3; ++a) {
      // The trilinear interpolant has kinks on cell faces; difference only inside one cell.
      const float cell = (p[a] - sdf.origin()[a]) / sdf.voxel();
      if (std::abs(cell - std::round(cell)) < 0.02f) continue;
      Eigen::Vector3f d = Eigen::Vector3f::Zero();
      d[a] = e;
      const float fd = (sdf.value(p + d) - sdf.value(p - d)) / (2 * e);
      EXPECT_NEAR(g[a], fd, 0.05f) << "axis " << a << " at " << p.transpose();
    }
  }
  // Outside the grid the value keeps growing with distance.
  EXPECT_GT(sdf.value({10, 0, 0}), sdf.value({2, 0, 0}) + 7.f);
}

TEST(SdfFromGaussians, FlatLayerBecomesAFloor) {
  GaussianCloud cloud;
  const int n = 40;
  cloud.resize(n * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const size_t g = static_cast<size_t>(i + n * j);
      cloud.positions[g] = {-2.f + 0.1f * i, -2.f + 0.1f * j, 0.f};
      cloud.scales[g] = {0.06f, 0.06f, 0.005f};
      cloud.opacities[g] = 0.9f;
    }
  const Sdf sdf = sdf_from_gaussians(cloud, {{-2, -2, -1}, {2, 2, 2}});
  EXPECT_NEAR(sdf.value({0, 0, 1.0f}), 1.0f, 0.15f);
  EXPECT_LT(sdf.value({0, 0, 0}), 0.05f);
  // Transparent Gaussians are not obstacles.
  for (auto& o : cloud.opacities) o = 0.002f;
  EXPECT_GT(sdf_from_gaussians(cloud, {{-2, -2, -1}, {2, 2, 2}}).value({0, 0, 0}), 0.5f);
}

TEST(Sdf, SaveLoadRoundTripAndBadFiles) {
  CollisionMesh mesh;
  add_box({{0, 0, 0}, {0.5f, 0.5f, 0.5f}}, &mesh);
  const Sdf sdf = sdf_from_mesh(mesh, {{-1, -1, -1}, {1, 1, 1}});
  const std::string dir = ::testing::TempDir() + "/sdf_io";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/sdf.bin";
  sdf.save(path);
  const Sdf back = Sdf::load(path);
  EXPECT_EQ(back.dims(), sdf.dims());
  EXPECT_EQ(back.values(), sdf.values());
  // Truncate by one float: a clear error, never a partial grid.
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 4);
  EXPECT_THROW(Sdf::load(path), core::InputError);
  std::ofstream(path, std::ios::trunc) << "not an sdf at all, but long enough to hold a header";
  EXPECT_THROW(Sdf::load(path), core::InputError);
  EXPECT_THROW(Sdf::load(dir + "/missing.bin"), core::InputError);
}

TEST(SdfFromMesh, RefusesAbsurdRegions) {
  CollisionMesh mesh;
  add_box({{0, 0, 0}, {0.5f, 0.5f, 0.5f}}, &mesh);
  EXPECT_THROW(sdf_from_mesh(mesh, {{-1e5f, -1e5f, -10}, {1e5f, 1e5f, 10}}), core::InputError);
  EXPECT_THROW(sdf_from_mesh(mesh, Aabb::empty()), core::InputError);
}

}  // namespace
}  // namespace skytopia::scene
