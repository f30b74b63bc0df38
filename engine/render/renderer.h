// The Renderer interface: a Gaussian cloud and a camera in, a Frame out. Backends: the CPU tile
// rasterizer (tile_rasterizer.h) and OpenGL through EGL (gl_renderer.h); make_renderer() picks one.
//
//   std::unique_ptr<render::Renderer> r = render::make_renderer(render::Backend::kAuto);
//   r->set_cloud(scene.gaussians, scene.spec.transform);   // once per scene
//   render::Frame f = r->render(camera, {.depth = true});  // every frame
//
// All backends implement the forward pass of the INRIA rasterizer (splat.h) and are held to it by
// tests against the per-pixel reference renderer (reference_renderer.h).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <string_view>

#include "engine/render/camera.h"
#include "engine/render/frame.h"
#include "engine/render/splat.h"
#include "engine/scene/gaussian_cloud.h"
#include "engine/scene/scene_spec.h"

namespace skytopia::render {

struct RenderOptions {
  bool depth = false;                                    ///< fill Frame::depth
  bool alpha = false;                                    ///< fill Frame::alpha
  Eigen::Vector3f background = Eigen::Vector3f::Zero();  ///< RGB in [0, 1], seen where T > 0
};

class Renderer {
 public:
  virtual ~Renderer() = default;

  /// "cpu" or "gl".
  virtual std::string name() const = 0;

  /// Prepares `cloud` for the renders that follow (covariances, uploads); the renderer keeps what
  /// it needs, so `cloud` may go away afterwards. `world_from_cloud` places the cloud in the world
  /// (scene.json's transform): the camera is moved into the cloud's own frame, so SH colours and
  /// the near plane are those of the original capture, and depth comes back in world metres.
  virtual void set_cloud(const scene::GaussianCloud& cloud,
                         const scene::Transform& world_from_cloud = {}) = 0;

  /// Renders the cloud last given to set_cloud() (an empty image before that).
  virtual Frame render(const Camera& camera, const RenderOptions& options = {}) = 0;
};

/// The camera as seen from inside a cloud placed in the world by `world_from_cloud`.
struct CloudView {
  ViewMatrix view;                  ///< camera_from_cloud, rigid, in the cloud's units
  Eigen::Vector3f camera_position;  ///< camera centre in the cloud frame
  float depth_scale = 1.f;          ///< world metres per cloud unit
};
CloudView cloud_view(const Camera& camera, const scene::Transform& world_from_cloud);

enum class Backend { kAuto, kCpu, kGl };

/// "auto", "cpu" or "gl"; throws core::InputError naming `input` otherwise.
Backend parse_backend(std::string_view text, std::string_view input = "--renderer");

/// A renderer of the requested kind. kAuto gives gl only on a hardware GPU (an EGL device that is
/// not Mesa's software rasterizer) and cpu otherwise. kGl throws core::InputError, saying which EGL
/// vendors and platforms were tried, when no OpenGL 4.5 context can be made. `threads` is for the
/// CPU backend (0: all cores).
std::unique_ptr<Renderer> make_renderer(Backend backend, int threads = 0);

}  // namespace skytopia::render
