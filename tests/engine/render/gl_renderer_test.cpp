// The OpenGL backend: its EGL context, analytic images, the per-pixel reference on a small cloud
// with view-dependent colour, and the CPU tile rasterizer on a scene of each family and a real
// capture. Mesa's llvmpipe is enough, and CI has it, so a missing context fails rather than skips.
#include "engine/render/gl_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include "engine/render/reference_renderer.h"
#include "engine/render/tile_rasterizer.h"
#include "engine/scene/gaussian_io.h"
#include "render_test_util.h"

namespace skytopia::render {
namespace {

using testing::catalogue_scene;
using testing::level_camera;
using testing::single_gaussian;

const Eigen::Vector3f kColor(0.2f, 0.6f, 0.9f);

float alpha_at(const Frame& f, int u, int v) {
  return f.alpha[static_cast<size_t>(v) * f.width + u];
}
float depth_at(const Frame& f, int u, int v) {
  return f.depth[static_cast<size_t>(v) * f.width + u];
}
Eigen::Vector3f rgb_at(const Frame& f, int u, int v) {
  const uint8_t* p = &f.rgb[(static_cast<size_t>(v) * f.width + u) * 3];
  return Eigen::Vector3f(p[0], p[1], p[2]) / 255.f;
}

double mean(const std::vector<float>& v) {
  double sum = 0.0;
  for (float x : v) sum += x;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

void expect_rgb_near(const Eigen::Vector3f& got, const Eigen::Vector3f& want, const char* where) {
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(got[c], want[c], 1.f / 255.f + 1e-4f) << where << " " << c;
  }
}

// A camera at `eye` looking at `target`, with `up` as close to image up as it allows.
Camera look_at(const Intrinsics& k, const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
               const Eigen::Vector3f& up) {
  Eigen::Matrix3f r;  // columns: camera x (right), y (down), z (forward) in the world
  r.col(2) = (target - eye).normalized();
  r.col(0) = r.col(2).cross(up).normalized();
  r.col(1) = r.col(2).cross(r.col(0));
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.linear() = r;
  pose.translation() = eye;
  return Camera(k, pose);
}

TEST(GlContext, StartsAndNamesItsRenderer) {
  const GlContext gl;
  std::cout << "EGL platform: " << gl.platform() << "\nGL_VENDOR: " << gl.gl_vendor()
            << "\nGL_RENDERER: " << gl.gl_renderer() << "\nGL_VERSION: " << gl.gl_version() << "\n";
  EXPECT_FALSE(gl.gl_vendor().empty());
  EXPECT_FALSE(gl.gl_renderer().empty());
  EXPECT_GE(std::stoi(gl.gl_version()), 4);
  EXPECT_EQ(hardware_gl_available(), !gl.is_software());
  EXPECT_EQ(make_gl_renderer()->name(), "gl");
}

// 65×65 pixels so that the principal point (32, 32) is a pixel centre; the Gaussian's screen
// covariance is exactly 25 px² (σ = 5 px) after the 0.3 px² dilation.
const Intrinsics kSmall = Intrinsics::from_fov(60.f, 65, 65);

scene::GaussianCloud centred_gaussian(float z) {
  const float sigma_px = std::sqrt(25.f - kDilation);
  return single_gaussian({0.f, 0.f, z}, sigma_px * z / kSmall.fx, 0.8f, kColor);
}

TEST(GlRenderer, AnalyticGaussianCentreFalloffAndCut) {
  GlRenderer gl;
  gl.set_cloud(centred_gaussian(5.f));
  const Frame f =
      gl.render(Camera(kSmall, Eigen::Isometry3f::Identity()), {.depth = true, .alpha = true});
  ASSERT_EQ(f.width, 65);
  ASSERT_EQ(f.height, 65);
  expect_rgb_near(rgb_at(f, 32, 32), 0.8f * kColor, "centre");
  expect_rgb_near(rgb_at(f, 37, 32), 0.8f * std::exp(-0.5f) * kColor, "1 sigma right");
  expect_rgb_near(rgb_at(f, 32, 27), 0.8f * std::exp(-0.5f) * kColor, "1 sigma up");
  for (int d : {0, 1, 5, 10, 15}) {
    const float want = 0.8f * std::exp(-0.5f * static_cast<float>(d * d) / 25.f);
    EXPECT_NEAR(alpha_at(f, 32 + d, 32), want, 1e-4f) << "offset " << d;
    EXPECT_NEAR(alpha_at(f, 32, 32 - d), want, 1e-4f) << "offset -" << d;
  }
  EXPECT_NEAR(depth_at(f, 32, 32), 5.f, 1e-4f);
  EXPECT_NEAR(depth_at(f, 40, 35), 5.f, 1e-4f);  // one Gaussian: its depth wherever it shows
  // The radius is ceil(3·sqrt(25 + sqrt(0.1))) = 16 px, so from x = 32 the splat's tile rect is
  // tiles 1..2 (pixels 16..47) both ways. It is cut at the rect's edge although α would still be
  // 0.8·e^(−256/50) ≈ 0.0048 > 1/255 at pixel 48, as INRIA's tile lists cut it.
  EXPECT_GT(alpha_at(f, 47, 32), kMinAlpha);
  EXPECT_GT(alpha_at(f, 16, 32), kMinAlpha);
  EXPECT_EQ(alpha_at(f, 48, 32), 0.f);
  EXPECT_EQ(alpha_at(f, 32, 48), 0.f);
  EXPECT_EQ(alpha_at(f, 15, 32), 0.f);
  EXPECT_EQ(depth_at(f, 0, 0), 0.f);
}

TEST(GlRenderer, ImageRowsRunTopToBottom) {
  // Up and to the right of the optical axis: a smaller v and a larger u than the centre.
  const Eigen::Vector3f mean(0.8f, -0.5f, 4.f);
  const Camera cam(kSmall, Eigen::Isometry3f::Identity());
  GlRenderer gl;
  gl.set_cloud(single_gaussian(mean, 0.05f, 0.9f, Eigen::Vector3f::Ones()));
  const Frame f = gl.render(cam, {.alpha = true});
  const Eigen::Vector2f want = cam.project(mean);
  int best = 0;
  for (int p = 1; p < f.width * f.height; ++p) {
    if (f.alpha[static_cast<size_t>(p)] > f.alpha[static_cast<size_t>(best)]) best = p;
  }
  EXPECT_EQ(best % f.width, std::lround(want.x()));
  EXPECT_EQ(best / f.width, std::lround(want.y()));
  EXPECT_LT(best / f.width, 32);
}

TEST(GlRenderer, BackgroundAndCloudTransform) {
  // The cloud is scaled by 2, turned and moved; the camera looks at the Gaussian from 10 world
  // metres, so it sees the same σ = 5 px image as a unit-scale Gaussian 5 m away.
  scene::Transform world_from_cloud;
  world_from_cloud.rotation = Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized());
  world_from_cloud.translation = {3.f, -2.f, 1.f};
  world_from_cloud.scale = 2.f;
  const scene::GaussianCloud cloud = centred_gaussian(5.f);
  const Eigen::Vector3f world_mean = world_from_cloud.apply(cloud.positions[0]);
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.translation() = world_mean - Eigen::Vector3f(0.f, 0.f, 10.f);
  const Eigen::Vector3f background(0.25f, 0.5f, 1.f);

  GlRenderer gl;
  gl.set_cloud(cloud, world_from_cloud);
  const Frame f = gl.render(Camera(kSmall, pose), {.depth = true, .background = background});
  expect_rgb_near(rgb_at(f, 32, 32), 0.8f * kColor + 0.2f * background, "centre");
  expect_rgb_near(rgb_at(f, 0, 0), background, "corner");
  EXPECT_NEAR(depth_at(f, 32, 32), 10.f, 1e-3f);  // world metres
  EXPECT_NEAR(depth_at(f, 37, 32), 10.f, 1e-3f);
}

TEST(GlRenderer, EmptyBeforeACloudAndAfterAnEmptyOne) {
  GlRenderer gl;
  const Eigen::Vector3f grey(0.5f, 0.5f, 0.5f);
  const Frame before =
      gl.render(Camera(kSmall, Eigen::Isometry3f::Identity()), {.alpha = true, .background = grey});
  ASSERT_EQ(before.rgb.size(), 65u * 65u * 3u);
  expect_rgb_near(rgb_at(before, 10, 50), grey, "background");
  EXPECT_EQ(alpha_at(before, 10, 50), 0.f);
  gl.set_cloud(scene::GaussianCloud{});
  const Frame after = gl.render(Camera(kSmall, Eigen::Isometry3f::Identity()));
  EXPECT_EQ(after.rgb, std::vector<uint8_t>(65u * 65u * 3u, 0));
}

// Degree-3 SH with random coefficients, random anisotropic Gaussians in front of the camera, some
// right at the near plane and some across the image border.
scene::GaussianCloud random_cloud(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  scene::GaussianCloud cloud;
  cloud.sh_degree = 3;
  cloud.resize(static_cast<size_t>(n));
  for (size_t i = 0; i < cloud.size(); ++i) {
    cloud.positions[i] = {2.5f * u(rng), 2.5f * u(rng), 3.f + 2.8f * u(rng)};
    cloud.scales[i] = Eigen::Vector3f(u(rng), u(rng), u(rng)).cwiseAbs() * 0.3f +
                      Eigen::Vector3f::Constant(0.01f);
    cloud.rotations[i] = Eigen::Vector4f(u(rng), u(rng), u(rng), u(rng)).normalized();
    cloud.opacities[i] = 0.5f + 0.5f * u(rng);
    float* sh = cloud.sh_of(i);
    for (int c = 0; c < cloud.sh_stride(); ++c) sh[c] = (c < 3 ? 1.f : 0.3f) * u(rng);
  }
  return cloud;
}

TEST(GlRenderer, MatchesTheReferenceOnARandomCloud) {
  const scene::GaussianCloud cloud = random_cloud(300, 7);
  scene::Transform world_from_cloud;
  world_from_cloud.scale = 1.5f;
  world_from_cloud.translation = {0.f, 0.f, -1.f};
  const Intrinsics k = Intrinsics::from_fov(kDefaultFovDeg, 96, 80);
  const Camera cam(k, Eigen::Isometry3f::Identity());
  const RenderOptions options{.depth = true, .alpha = true, .background = {0.1f, 0.2f, 0.3f}};
  GlRenderer gl;
  gl.set_cloud(cloud, world_from_cloud);
  const Frame got = gl.render(cam, options);
  const Frame want = render_reference(cloud, world_from_cloud, cam, options);
  const double db = psnr(got, want);
  std::cout << "GL vs reference: " << db << " dB\n";
  EXPECT_GT(mean(want.alpha), 0.3) << "the cloud must fill much of the view";
  EXPECT_GE(db, 45.0);
  double alpha_error = 0.0, depth_error = 0.0;
  for (size_t p = 0; p < got.pixels(); ++p) {
    alpha_error = std::max(alpha_error, std::abs(double(got.alpha[p]) - want.alpha[p]));
    if (want.alpha[p] > 0.1f) {
      depth_error = std::max(depth_error, std::abs(double(got.depth[p]) - want.depth[p]));
    }
  }
  EXPECT_LT(alpha_error, 1e-3);
  EXPECT_LT(depth_error, 1e-2);
}

// GL and the CPU tile rasterizer of the same cloud and camera.
void expect_matches_cpu(const scene::GaussianCloud& cloud, const Camera& cam, const char* name) {
  GlRenderer gl;
  TileRasterizer cpu(2);
  gl.set_cloud(cloud);
  cpu.set_cloud(cloud);
  const RenderOptions options{.depth = true, .alpha = true};
  const Frame a = gl.render(cam, options);
  const Frame b = cpu.render(cam, options);
  const double db = psnr(a, b);
  double alpha_error = 0.0, depth_error = 0.0, covered = 0.0;
  for (size_t p = 0; p < a.pixels(); ++p) {
    alpha_error += std::abs(a.alpha[p] - b.alpha[p]);
    if (b.alpha[p] > 0.5f) {
      depth_error += std::abs(a.depth[p] - b.depth[p]) / b.depth[p];
      ++covered;
    }
  }
  alpha_error /= static_cast<double>(a.pixels());
  depth_error /= std::max(covered, 1.0);
  std::cout << name << ": " << cloud.size() << " Gaussians, " << 100.0 * mean(b.alpha)
            << "% covered, GL vs CPU " << db << " dB, mean |alpha difference| " << alpha_error
            << ", mean relative depth difference " << depth_error << "\n";
  EXPECT_GT(mean(b.alpha), 0.3) << name << ": the scene must fill much of the view";
  EXPECT_GE(db, 35.0) << name;
  EXPECT_LT(alpha_error, 1e-3) << name;
  EXPECT_LT(depth_error, 1e-3) << name;
}

TEST(GlRenderer, MatchesTheTileRasterizerOnEachFamily) {
  const Intrinsics k = Intrinsics::from_fov(kDefaultFovDeg, 128, 128);
  for (const char* id : {"indoor-01", "urban-01", "vegetation-01"}) {
    const testing::TestScene s = catalogue_scene(id);
    expect_matches_cpu(s.cloud, level_camera(k, s.viewpoint, 0.6f), id);
  }
}

TEST(GlRenderer, MatchesTheTileRasterizerOnACapture) {
  const scene::GaussianCloud cloud =
      scene::read_gaussians(std::string(SKYTOPIA_TESTDATA_DIR) + "/inria-sh3-3027.ply");
  ASSERT_EQ(cloud.sh_degree, 3);
  const scene::Aabb box = cloud.bounds();
  // Just outside the box, past its nearest face (y), looking back at its centre.
  const Eigen::Vector3f eye = box.center() - Eigen::Vector3f(0.f, 0.6f * box.size().y(), 0.f);
  const Intrinsics k = Intrinsics::from_fov(kDefaultFovDeg, 128, 128);
  expect_matches_cpu(cloud, look_at(k, eye, box.center(), -Eigen::Vector3f::UnitZ()),
                     "inria-sh3-3027");
}

TEST(GlRenderer, TwoRenderersInterleave) {
  const scene::GaussianCloud cloud = random_cloud(200, 3);
  const Camera cam(Intrinsics::from_fov(kDefaultFovDeg, 64, 48), Eigen::Isometry3f::Identity());
  GlRenderer first, second;
  first.set_cloud(cloud);
  const Frame a = first.render(cam);
  second.set_cloud(random_cloud(50, 4));
  second.render(cam);
  EXPECT_EQ(first.render(cam).rgb, a.rgb);
  second.set_cloud(cloud);
  EXPECT_EQ(second.render(cam).rgb, a.rgb);
}

}  // namespace
}  // namespace skytopia::render
