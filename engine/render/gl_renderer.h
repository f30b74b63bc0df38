// The OpenGL backend: the INRIA forward pass (splat.h) on the GPU through a headless EGL context.
//
//   std::unique_ptr<render::Renderer> gl = render::make_gl_renderer();  // throws if no GL 4.5
//   gl->set_cloud(scene.gaussians, scene.spec.transform);
//   render::Frame f = gl->render(camera, {.depth = true, .alpha = true});
//
// Per frame: a compute shader projects and colours every Gaussian as splat.h does and appends the
// survivors' (depth, index) to the sort slots; a bitonic sort orders them by depth, ties by index.
// Then one instanced quad per visible splat covers its tile rectangle, cut to the box where its α
// can reach 1/255 (the pixels it leaves out would all be discarded), so every pixel of every tile
// it touches is blended, as in INRIA's per-tile loop; the fragment shader evaluates splat_alpha()
// and blending composites front to back into float attachments (colour and 1 − T, and depth when
// asked). The only difference from INRIA is that blending cannot stop a pixel once T < 1e-4 (see
// gl_renderer.cpp).
//
// The renderer owns its GL context; it may be used from any thread, one at a time.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/render/gl_context.h"
#include "engine/render/renderer.h"

namespace skytopia::render {

class GlRenderer final : public Renderer {
 public:
  /// Creates the context and the programs. Throws core::InputError when no OpenGL 4.5 core
  /// context can be made (see GlContext).
  GlRenderer();

  std::string name() const override { return "gl"; }
  /// Throws core::InputError when the cloud does not fit this GL's buffer or dispatch limits.
  void set_cloud(const scene::GaussianCloud& cloud,
                 const scene::Transform& world_from_cloud = {}) override;
  Frame render(const Camera& camera, const RenderOptions& options = {}) override;

  const GlContext& context() const { return context_; }

 private:
  void resize_target(int width, int height);
  void sort_keys(unsigned length);

  // Every GL object below belongs to context_ and is deleted with it.
  GlContext context_;
  unsigned preprocess_ = 0, sort_local_ = 0, sort_global_ = 0, draw_ = 0;  // programs
  unsigned vao_ = 0;
  // Storage buffers: the cloud, then per frame the splats, the sort keys and values, and the count
  // of visible splats.
  unsigned gaussians_ = 0, covariances_ = 0, sh_ = 0;
  unsigned splats_ = 0, keys_ = 0, values_ = 0, counter_ = 0;
  // The framebuffer and its RGBA32F attachments: colour with 1 − T, and depth with 1 − T.
  unsigned framebuffer_ = 0, color_ = 0, depth_ = 0;
  int width_ = 0, height_ = 0;

  size_t n_ = 0;
  size_t sort_capacity_ = 0;  ///< sort slots: a power of two ≥ n_ and ≥ one local sort block
  int sh_degree_ = 0;
  int sh_stride_ = 3;
  scene::Transform world_from_cloud_;
  std::vector<float> color_pixels_, depth_pixels_;  ///< readback, [height][width][4] and [h][w]
};

/// A GlRenderer. Throws core::InputError("--renderer gl", ...) when no context can be made.
std::unique_ptr<Renderer> make_gl_renderer();

}  // namespace skytopia::render
