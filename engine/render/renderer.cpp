#include "engine/render/renderer.h"

#include "engine/core/error.h"
#include "engine/render/gl_renderer.h"
#include "engine/render/tile_rasterizer.h"

namespace skytopia::render {

CloudView cloud_view(const Camera& camera, const scene::Transform& world_from_cloud) {
  // world = s·R·p + t, so p = Rᵀ(world − t)/s; the camera's rotation composes with Rᵀ and its
  // centre moves like any point. Dividing the camera-frame coordinates by s keeps the view rigid.
  const float s = world_from_cloud.scale;
  const Eigen::Matrix3f r = world_from_cloud.rotation.normalized().toRotationMatrix();
  const Eigen::Matrix3f world_from_camera = camera.world_from_camera().linear();
  const Eigen::Vector3f centre =
      r.transpose() * (camera.position() - world_from_cloud.translation) / s;
  const Eigen::Matrix3f camera_from_cloud = world_from_camera.transpose() * r;
  CloudView v;
  v.view = ViewMatrix::from(camera_from_cloud, -camera_from_cloud * centre);
  v.camera_position = centre;
  v.depth_scale = s;
  return v;
}

Backend parse_backend(std::string_view text, std::string_view input) {
  if (text == "auto") return Backend::kAuto;
  if (text == "cpu") return Backend::kCpu;
  if (text == "gl") return Backend::kGl;
  throw core::InputError(std::string(input),
                         "unknown renderer '" + std::string(text) + "' (expected auto, cpu or gl)");
}

std::unique_ptr<Renderer> make_renderer(Backend backend, int threads) {
  switch (backend) {
    case Backend::kCpu:
      return std::make_unique<TileRasterizer>(threads);
    case Backend::kGl:
      return make_gl_renderer();
    case Backend::kAuto:
      if (hardware_gl_available()) return make_gl_renderer();
      return std::make_unique<TileRasterizer>(threads);
  }
  SKY_DEMAND(false);
  return nullptr;
}

}  // namespace skytopia::render
