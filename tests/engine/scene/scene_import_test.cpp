#include "engine/scene/scene_import.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "engine/core/error.h"
#include "engine/scene/gaussian_ply.h"

namespace skytopia::scene {
namespace {

TEST(SceneImport, UpAxisRotationTakesTheAxisToWorldUp) {
  for (const std::string up : {"x", "+x", "-x", "y", "-y", "z", "+z", "-z"}) {
    const float sign = up[0] == '-' ? -1.f : 1.f;
    const char axis = up.back();
    const Eigen::Vector3f u = sign * Eigen::Vector3f::Unit(axis - 'x');
    EXPECT_TRUE((up_axis_rotation(up) * u).isApprox(Eigen::Vector3f::UnitZ(), 1e-5f)) << up;
  }
  EXPECT_THROW(up_axis_rotation("up"), core::InputError);
  EXPECT_THROW(up_axis_rotation(""), core::InputError);
}

TEST(SceneImport, TransformCloudMovesMeansScalesAndRotations) {
  GaussianCloud c;
  c.resize(1);
  c.positions[0] = {0, -1, 0};
  c.scales[0] = {0.1f, 0.2f, 0.3f};
  Transform t;
  t.rotation = up_axis_rotation("-y");
  t.scale = 2.f;
  t.translation = {0, 0, 1};
  const GaussianCloud w = transform_cloud(c, t);
  EXPECT_TRUE(w.positions[0].isApprox(Eigen::Vector3f(0, 0, 3)));
  EXPECT_TRUE(w.scales[0].isApprox(Eigen::Vector3f(0.2f, 0.4f, 0.6f)));
  const Eigen::Vector4f& q = w.rotations[0];
  EXPECT_TRUE(Eigen::Quaternionf(q[0], q[1], q[2], q[3]).isApprox(t.rotation));
}

TEST(SceneImport, RealCapturePlacedOnTheFloorWithAField) {
  ImportOptions o;
  const Scene s = import_capture(std::string(SKYTOPIA_TESTDATA_DIR) + "/inria-sh3-3027.ply", o);
  EXPECT_EQ(s.spec.gaussian_count, 3027u);
  EXPECT_EQ(s.spec.sh_degree, 3);
  EXPECT_EQ(s.spec.sdf_source, "gaussians");
  EXPECT_FLOAT_EQ(s.spec.bounds.min.z(), 0.f);
  EXPECT_GE(s.spec.bounds.max.z(), 3.f);
  EXPECT_LT(s.spec.flight_z_min, s.spec.flight_z_max);
  EXPECT_FALSE(s.sdf.empty());
  EXPECT_GE(s.spec.navigable_area_m2, 0.0);
  // The SDF is in the world frame: it covers the bounds up to the headroom over the flight band.
  Eigen::Vector3f mid = s.spec.bounds.center();
  mid.z() = s.spec.flight_z_max;
  EXPECT_TRUE(s.sdf.box().contains(mid));
}

TEST(SceneImport, SavedSceneLoadsBack) {
  ImportOptions o;
  o.id = "garden";
  const Scene s = import_capture(std::string(SKYTOPIA_TESTDATA_DIR) + "/antimatter-5691.splat", o);
  const std::string dir = ::testing::TempDir() + "/import_roundtrip/garden";
  std::filesystem::remove_all(dir);
  save_scene(s, dir);
  const Scene back = load_scene(dir);
  EXPECT_EQ(back.spec.id, "garden");
  EXPECT_EQ(back.gaussians.size(), 5691u);
  EXPECT_EQ(back.sdf.values(), s.sdf.values());
  // Saving again replaces it whole and leaves no temporary folders behind.
  save_scene(s, dir);
  size_t entries = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(std::filesystem::path(dir).parent_path())) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1u);
}

}  // namespace
}  // namespace skytopia::scene
