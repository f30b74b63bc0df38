// Helpers for the tests of the agents that fly by depth: a renderer of depth alone, whose rays are
// marched through the scene's SDF so that a test scene needs no Gaussians, and the check that an
// agent refuses a view without its depth plane.
//
//   nav::testing::SdfDepthRenderer renderer(scene);
//   eval::EpisodeRunner runner(scene, &renderer, options);
//   EXPECT_TRUE(nav::testing::refuses_views_without_depth(agent));
#pragma once

#include <algorithm>
#include <string>

#include "engine/core/error.h"
#include "engine/eval/agent.h"
#include "engine/render/renderer.h"
#include "engine/scene/scene_folder.h"

namespace skytopia::nav::testing {

// Depth only: each pixel's ray marched through the scene's SDF until it is within 1 cm of a
// surface (0 where it leaves the bounds).
class SdfDepthRenderer : public render::Renderer {
 public:
  explicit SdfDepthRenderer(const scene::Scene& s) : scene_(s) {}
  std::string name() const override { return "sdf"; }
  void set_cloud(const scene::GaussianCloud&, const scene::Transform&) override {}
  render::Frame render(const render::Camera& camera, const render::RenderOptions&) override {
    const render::Intrinsics& k = camera.intrinsics();
    render::Frame f = render::Frame::sized(k.width, k.height, true, false);
    const Eigen::Vector3f axis = camera.world_from_camera().linear().col(2);
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u) {
        const Eigen::Vector3f ray = camera.ray(u + 0.5f, v + 0.5f);
        float t = 0.f;
        for (int i = 0; i < 200 && t < 10.f; ++i) {
          const Eigen::Vector3f p = camera.position() + t * ray;
          const float d = scene_.sdf.value(p);
          if (d < 0.01f) {
            f.depth[static_cast<size_t>(v) * k.width + u] = t * ray.dot(axis);
            break;
          }
          t += std::max(d, 0.01f);
        }
      }
    return f;
  }

 private:
  const scene::Scene& scene_;
};

/// Whether `agent` refuses a view that carries no depth plane, as an internal error.
inline bool refuses_views_without_depth(eval::Agent& agent) {
  render::Frame colour_only = render::Frame::sized(8, 8, false, false);
  eval::Observation obs;
  obs.image = &colour_only;
  try {
    agent.act(obs);
  } catch (const core::InternalError&) {
    return true;
  }
  return false;
}

}  // namespace skytopia::nav::testing
