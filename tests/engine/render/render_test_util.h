// Scenes and cameras shared by the renderer tests.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "engine/render/camera.h"
#include "engine/scene/catalogue.h"
#include "engine/scene/gaussian_cloud.h"
#include "engine/scene/procedural/procedural.h"

namespace skytopia::render::testing {

/// One Gaussian: isotropic standard deviation `sigma`, flat colour `rgb`, SH degree 0.
inline scene::GaussianCloud single_gaussian(const Eigen::Vector3f& mean, float sigma, float opacity,
                                            const Eigen::Vector3f& rgb) {
  scene::GaussianCloud cloud;
  cloud.resize(1);
  cloud.positions[0] = mean;
  cloud.scales[0] = Eigen::Vector3f::Constant(sigma);
  cloud.rotations[0] = Eigen::Vector4f(1, 0, 0, 0);
  cloud.opacities[0] = opacity;
  for (int c = 0; c < 3; ++c) cloud.sh[static_cast<size_t>(c)] = scene::rgb_to_sh_dc(rgb[c]);
  return cloud;
}

/// A catalogue scene's Gaussians (without its SDF) and a free viewpoint: the bounds centre at the
/// middle of the flight band.
struct TestScene {
  scene::GaussianCloud cloud;
  Eigen::Vector3f viewpoint;
};

inline TestScene catalogue_scene(const std::string& id) {
  const scene::CatalogueEntry* e = scene::find_scene(id);
  const scene::procedural::ScenePlan plan = scene::procedural::plan_scene(e->family, e->seed);
  TestScene t{scene::procedural::sample_gaussians(plan), plan.bounds.center()};
  t.viewpoint.z() = 0.5f * (plan.flight_z_min + plan.flight_z_max);
  return t;
}

/// A camera at `position` in the world looking along `yaw` (radians from +x), level.
inline Camera level_camera(const Intrinsics& k, const Eigen::Vector3f& position, float yaw,
                           float pitch = 0.f, float roll = 0.f) {
  return Camera::from_body(k, position, orientation_from_ypr(yaw, pitch, roll), CameraMount{});
}

}  // namespace skytopia::render::testing
