// The CPU tile rasterizer against analytic images, against the per-pixel reference renderer, and on
// the geometric facts a camera must get right (depth, tilt, up axis, view-dependent colour).
#include "engine/render/tile_rasterizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "engine/render/reference_renderer.h"
#include "engine/scene/gaussian_io.h"
#include "engine/scene/gaussian_ply.h"
#include "engine/scene/scene_import.h"
#include "render_test_util.h"
#include "tests/engine/scene/io_test_util.h"

namespace skytopia::render {
namespace {

using testing::catalogue_scene;
using testing::level_camera;
using testing::single_gaussian;

const Intrinsics kDefault = Intrinsics::from_fov(kDefaultFovDeg, 256, 256);

float alpha_at(const Frame& f, int u, int v) {
  return f.alpha[static_cast<size_t>(v) * f.width + u];
}
int red_at(const Frame& f, int u, int v) {
  return f.rgb[(static_cast<size_t>(v) * f.width + u) * 3];
}

// A white Gaussian 5 m ahead whose screen covariance is exactly 25 px² (σ = 5 px) after the 0.3 px²
// dilation, centred on pixel (128, 128), the corner of tiles (7, 7)..(8, 8).
scene::GaussianCloud analytic_gaussian() {
  const float z = 5.f;
  const float sigma_px = std::sqrt(25.f - kDilation);
  const Eigen::Vector3f mean((128.f - kDefault.cx) * z / kDefault.fx,
                             (128.f - kDefault.cy) * z / kDefault.fy, z);
  return single_gaussian(mean, sigma_px * z / kDefault.fx, 0.8f, Eigen::Vector3f::Ones());
}

void expect_analytic_profile(const Frame& f) {
  // α = o·exp(−d²/2σ²) along the row through the centre.
  for (int d : {0, 1, 5, 10, 15}) {
    const float want = 0.8f * std::exp(-0.5f * static_cast<float>(d * d) / 25.f);
    EXPECT_NEAR(alpha_at(f, 128 + d, 128), want, 1e-4f) << "offset " << d;
    EXPECT_NEAR(alpha_at(f, 128 - d, 128), want, 1e-4f) << "offset -" << d;
  }
  EXPECT_EQ(red_at(f, 128, 128), static_cast<int>(std::lround(0.8f * 255.f)));
  // The radius is ceil(3·sqrt(25 + sqrt(0.1))) = 16 px, so the splat reaches tiles 7 and 8 only:
  // at 3σ (15 px) it still shows, one pixel further (pixel 144, tile 9) it is cut.
  EXPECT_GT(alpha_at(f, 143, 128), kMinAlpha);
  EXPECT_EQ(alpha_at(f, 144, 128), 0.f);
  EXPECT_EQ(alpha_at(f, 128, 144), 0.f);
  EXPECT_GT(alpha_at(f, 112, 128), 0.f);  // 16 px left, still in tile 7
  EXPECT_EQ(alpha_at(f, 111, 128), 0.f);
}

TEST(TileRasterizer, AnalyticGaussianCentreFalloffAndCut) {
  const Camera cam(kDefault, Eigen::Isometry3f::Identity());
  TileRasterizer cpu(2);
  cpu.set_cloud(analytic_gaussian());
  expect_analytic_profile(cpu.render(cam, {.alpha = true}));
}

TEST(ReferenceRenderer, AnalyticGaussianCentreFalloffAndCut) {
  const Camera cam(kDefault, Eigen::Isometry3f::Identity());
  expect_analytic_profile(render_reference(analytic_gaussian(), {}, cam, {.alpha = true}));
}

TEST(TileRasterizer, BrokenGaussiansDrawNothing) {
  // NaN and infinite values and absurd sizes from a damaged capture are culled, not drawn and not
  // undefined behaviour; the one sound Gaussian renders as it would alone.
  const scene::GaussianCloud good = analytic_gaussian();
  scene::GaussianCloud cloud = good;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  cloud.append(single_gaussian({nan, 0.f, 5.f}, 0.1f, 0.9f, Eigen::Vector3f::Ones()));
  cloud.append(single_gaussian({0.f, 0.f, 5.f}, inf, 0.9f, Eigen::Vector3f::Ones()));
  cloud.append(single_gaussian({1e30f, 0.f, 5.f}, 0.1f, 0.9f, Eigen::Vector3f::Ones()));
  cloud.append(single_gaussian({0.f, 0.f, 0.21f}, 1e18f, 0.9f, Eigen::Vector3f::Ones()));
  const Camera cam(kDefault, Eigen::Isometry3f::Identity());
  TileRasterizer cpu(2), alone(2);
  cpu.set_cloud(cloud);
  alone.set_cloud(good);
  EXPECT_EQ(cpu.render(cam).rgb, alone.render(cam).rgb);
}

TEST(TileRasterizer, EmptyCloudGivesTheBackground) {
  TileRasterizer cpu(1);
  const Frame f = cpu.render(Camera(kDefault, Eigen::Isometry3f::Identity()),
                             {.background = Eigen::Vector3f(0, 1, 0)});
  ASSERT_EQ(f.rgb.size(), 256u * 256u * 3u);
  EXPECT_EQ(f.rgb[0], 0);
  EXPECT_EQ(f.rgb[1], 255);
}

// The CPU backend against the reference on `cloud` seen by `cam`: at 1 and 2 threads (the same
// image), and with the portable 4-lane code as well as the best the CPU has.
void expect_matches_reference(const scene::GaussianCloud& cloud, const Camera& cam,
                              const scene::Transform& tf = {}) {
  const Frame want = render_reference(cloud, tf, cam, {.alpha = true});
  TileRasterizer one(1), two(2), portable(2, TileRasterizer::Isa::kPortable);
  for (TileRasterizer* r : {&one, &two, &portable}) r->set_cloud(cloud, tf);
  const Frame got = two.render(cam, {.alpha = true});
  EXPECT_EQ(one.render(cam).rgb, got.rgb) << "the thread count changed the image";
  double drawn = 0.0;
  for (float a : got.alpha) drawn += a;
  EXPECT_GT(drawn / static_cast<double>(got.pixels()), 0.3) << "the view is mostly empty";
  const double best = psnr(got, want), plain = psnr(portable.render(cam), want);
  EXPECT_GE(best, 45.0) << two.isa();
  EXPECT_GE(plain, 45.0) << "portable";
  std::printf("PSNR against the reference: %.1f dB (%s), %.1f dB (portable)\n", best,
              two.isa().c_str(), plain);
}

class FamilyScene : public ::testing::TestWithParam<const char*> {};

TEST_P(FamilyScene, CpuMatchesReference) {
  const testing::TestScene s = catalogue_scene(GetParam());
  const Intrinsics k = Intrinsics::from_fov(kDefaultFovDeg, 96, 96);
  expect_matches_reference(s.cloud, level_camera(k, s.viewpoint, 0.6f, 0.1f, 0.05f));
}

INSTANTIATE_TEST_SUITE_P(Families, FamilyScene,
                         ::testing::Values("indoor-01", "urban-01", "vegetation-01"));

TEST(TileRasterizer, InriaCaptureMatchesReference) {
  const scene::GaussianCloud cloud =
      scene::read_gaussians(std::string(SKYTOPIA_TESTDATA_DIR) + "/inria-sh3-3027.ply");
  ASSERT_EQ(cloud.sh_degree, 3);
  const scene::Aabb box = cloud.bounds();
  const Eigen::Vector3f centre = box.center();
  // Look at the centre along the capture's +z (with its y down), from a quarter of its size away.
  const Eigen::Vector3f eye = centre - Eigen::Vector3f(0, 0, 0.25f * (box.max - box.min).norm());
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.translation() = eye;
  expect_matches_reference(cloud, Camera(Intrinsics::from_fov(60.f, 128, 96), pose));
}

TEST(TileRasterizer, CloudTransformMovesTheCameraNotTheCloud) {
  // A rotated, shifted, scaled cloud seen through its transform looks like the same Gaussians moved
  // into the world (SH degree 0, so no colour rotation is involved).
  const testing::TestScene s = catalogue_scene("indoor-02");
  scene::Transform tf;
  tf.rotation = Eigen::Quaternionf(Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized()));
  tf.translation = {3.f, -1.f, 2.f};
  tf.scale = 1.f;
  const scene::GaussianCloud world = scene::transform_cloud(s.cloud, tf);
  const Camera cam =
      level_camera(Intrinsics::from_fov(kDefaultFovDeg, 96, 96), tf.apply(s.viewpoint), 1.f);
  TileRasterizer a(2), b(2);
  a.set_cloud(s.cloud, tf);
  b.set_cloud(world);
  const Frame fa = a.render(cam, {.depth = true}), fb = b.render(cam, {.depth = true});
  EXPECT_GE(psnr(fa, fb), 45.0);
  expect_matches_reference(s.cloud, cam, tf);
}

// A wall of flat, overlapping Gaussians filling the view, `distance` ahead along +x of a camera at
// the origin looking along +x.
scene::GaussianCloud wall(float distance) {
  scene::GaussianCloud cloud;
  const int n = 121;
  cloud.resize(static_cast<size_t>(n * n));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const size_t g = static_cast<size_t>(i * n + j);
      cloud.positions[g] = {distance, -6.f + 0.1f * i, -6.f + 0.1f * j};
      cloud.scales[g] = {0.002f, 0.08f, 0.08f};
      cloud.rotations[g] = {1, 0, 0, 0};
      cloud.opacities[g] = 0.9f;
    }
  }
  return cloud;
}

TEST(TileRasterizer, DepthOfAPlane) {
  TileRasterizer cpu(2);
  const Camera cam = level_camera(kDefault, Eigen::Vector3f::Zero(), 0.f);
  for (float d : {2.f, 4.f}) {
    cpu.set_cloud(wall(d));
    const Frame f = cpu.render(cam, {.depth = true, .alpha = true});
    for (int v = 8; v < 256; v += 40) {
      for (int u = 8; u < 256; u += 40) {
        ASSERT_GT(alpha_at(f, u, v), 0.99f);
        EXPECT_NEAR(f.depth[static_cast<size_t>(v) * 256 + u], d, 1e-3f * d);
      }
    }
  }
  // The same wall at 2 cloud units, scaled ×2 into the world, is 4 m away.
  scene::Transform tf;
  tf.scale = 2.f;
  cpu.set_cloud(wall(2.f), tf);
  const Frame f = cpu.render(cam, {.depth = true});
  EXPECT_NEAR(f.depth[128 * 256 + 128], 4.f, 4e-3f);
}

TEST(TileRasterizer, EqualDepthsKeepIndexOrder) {
  // Every Gaussian of a wall facing the camera has the same depth; alternate colours make the
  // blend order visible, and it must be the reference's (index order), on any thread count.
  scene::GaussianCloud cloud = wall(3.f);
  for (size_t g = 0; g < cloud.size(); ++g) {
    cloud.sh[g * 3 + g % 3] = scene::rgb_to_sh_dc(1.f);
  }
  expect_matches_reference(cloud, level_camera(Intrinsics::from_fov(kDefaultFovDeg, 64, 64),
                                               Eigen::Vector3f::Zero(), 0.f));
}

// The row where a thin horizontal line 20 m ahead at eye level crosses column u: the centroid of
// the column's brightness.
float horizon_row(const Frame& f, int u) {
  double sum = 0.0, weighted = 0.0;
  for (int v = 0; v < f.height; ++v) {
    const double r = red_at(f, u, v);
    sum += r;
    weighted += r * v;
  }
  return sum > 0.0 ? static_cast<float>(weighted / sum) : -1.f;
}

scene::GaussianCloud horizon_line() {
  scene::GaussianCloud cloud;
  const int n = 1201;
  cloud.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    cloud.positions[static_cast<size_t>(i)] = {20.f, -30.f + 0.05f * i, 0.f};
    cloud.scales[static_cast<size_t>(i)] = Eigen::Vector3f::Constant(0.03f);
    cloud.rotations[static_cast<size_t>(i)] = {1, 0, 0, 0};
    cloud.opacities[static_cast<size_t>(i)] = 0.9f;
    cloud.sh[static_cast<size_t>(i) * 3] = scene::rgb_to_sh_dc(1.f);
  }
  return cloud;
}

TEST(TileRasterizer, CameraTiltMovesTheHorizon) {
  TileRasterizer cpu(2);
  cpu.set_cloud(horizon_line());
  const float cy = kDefault.cy;
  const Frame level = cpu.render(level_camera(kDefault, Eigen::Vector3f::Zero(), 0.f));
  EXPECT_NEAR(horizon_row(level, 128), cy, 0.3f);

  // Nose 10° down: the horizon rises by fy·tan(10°) ≈ 25.7 px.
  const float pitch = 10.f * static_cast<float>(M_PI) / 180.f;
  const Frame down = cpu.render(level_camera(kDefault, Eigen::Vector3f::Zero(), 0.f, pitch));
  EXPECT_NEAR(horizon_row(down, 128), cy - kDefault.fy * std::tan(pitch), 0.3f);

  // Rolled 5° left side up: the horizon turns about the centre, its right end up.
  const float roll = 5.f * static_cast<float>(M_PI) / 180.f;
  const Frame rolled = cpu.render(level_camera(kDefault, Eigen::Vector3f::Zero(), 0.f, 0.f, roll));
  const float rise = horizon_row(rolled, 64) - horizon_row(rolled, 192);
  EXPECT_NEAR(rise, 128.f * std::tan(roll), 0.6f);
}

TEST(TileRasterizer, ViewDependentColourFollowsTheShBasis) {
  // Degree 1, grey DC, and a red coefficient on the x basis function (−C1·x): seen looking along
  // +x the Gaussian is darker red than seen looking along −x, by the predicted amounts.
  scene::GaussianCloud cloud =
      single_gaussian({5.f, 0.f, 0.f}, 0.4f, 0.99f, Eigen::Vector3f::Constant(0.5f));
  cloud.sh_degree = 1;
  cloud.sh.assign(12, 0.f);
  cloud.sh[3 * 3 + 0] = 0.6f;
  constexpr float kC1 = 0.4886025119029199f;
  TileRasterizer cpu(1);
  cpu.set_cloud(cloud);
  const Frame from_west = cpu.render(level_camera(kDefault, {0.f, 0.f, 0.f}, 0.f), {.alpha = true});
  const Frame from_east = cpu.render(
      level_camera(kDefault, {10.f, 0.f, 0.f}, static_cast<float>(M_PI)), {.alpha = true});
  const float a = alpha_at(from_west, 128, 128);
  ASSERT_GT(a, 0.98f);
  EXPECT_NEAR(red_at(from_west, 128, 128), 255.f * a * (0.5f - kC1 * 0.6f), 1.f);
  EXPECT_NEAR(red_at(from_east, 128, 128), 255.f * a * (0.5f + kC1 * 0.6f), 1.f);
  EXPECT_NEAR(from_west.rgb[(128 * 256 + 128) * 3 + 1], 255.f * a * 0.5f, 1.f);  // green unchanged
}

TEST(TileRasterizer, ColmapCaptureImportedWithUpMinusYRendersUpright) {
  // A pole in COLMAP orientation (y down): red at its top (y = −3), green at its foot (y = −0.5),
  // on a grey ground sheet at y = 0.
  scene::GaussianCloud capture;
  auto add = [&](const Eigen::Vector3f& p, float sigma, const Eigen::Vector3f& rgb) {
    capture.append(single_gaussian(p, sigma, 0.95f, rgb));
  };
  for (int i = -20; i <= 20; ++i) {
    for (int j = -20; j <= 20; ++j) add({0.25f * i, 0.f, 0.25f * j}, 0.15f, {0.5f, 0.5f, 0.5f});
  }
  for (int i = 0; i < 10; ++i) add({0.f, -3.f + 0.1f * i, 0.f}, 0.1f, {1.f, 0.f, 0.f});
  for (int i = 0; i < 10; ++i) add({0.f, -1.5f + 0.1f * i, 0.f}, 0.1f, {0.f, 1.f, 0.f});
  const std::string dir = scene::testing::temp_dir();
  scene::write_gaussian_ply(capture, dir + "/pole.ply");
  scene::ImportOptions options;
  options.up = "-y";
  options.scale = 1.f;
  const scene::Scene s = scene::import_capture(dir + "/pole.ply", options);

  // Stand 6 m from the pole's middle, level, and look at it.
  const Eigen::Vector3f mid = s.spec.transform.apply({0.f, -1.75f, 0.f});
  const Eigen::Vector3f eye = mid - Eigen::Vector3f(6.f, 0.f, 0.f);
  TileRasterizer cpu(2);
  cpu.set_cloud(s.gaussians, s.spec.transform);
  const Frame f = cpu.render(level_camera(kDefault, eye, 0.f));
  double red_row = 0, red_n = 0, green_row = 0, green_n = 0;
  for (int v = 0; v < 256; ++v) {
    for (int u = 0; u < 256; ++u) {
      const uint8_t* px = &f.rgb[(static_cast<size_t>(v) * 256 + u) * 3];
      if (px[0] > 150 && px[1] < 60) red_row += v, ++red_n;
      if (px[1] > 150 && px[0] < 60) green_row += v, ++green_n;
    }
  }
  ASSERT_GT(red_n, 20);
  ASSERT_GT(green_n, 20);
  EXPECT_LT(red_row / red_n + 20.0, green_row / green_n)
      << "red (top of the pole) must be above green";
}

}  // namespace
}  // namespace skytopia::render
