// The naive baseline for bench_render: Gaussians drawn the way browser splat viewers (such as
// antimatter15/splat) draw them, as one depth-sorted instanced quad each, with no tiles.
//
//   bench::NaiveSplatGl naive(scene.gaussians);      // cloud in the world frame
//   render::Frame f = naive.render(camera);          // RGB only, black background
//
// Per frame the CPU computes every Gaussian's view depth, drops those at or behind the near plane
// and counting-sorts the rest back to front on 16-bit depth, as the viewers do, then uploads the
// order as an instance attribute. The vertex shader projects each Gaussian (EWA covariance through
// the perspective Jacobian, +0.3 px² dilation) onto a square of half-size 3σ of its major axis,
// dropping centres beyond 1.2× the image as the viewers do; the fragment shader evaluates exp(-½ dᵀ
// Σ⁻¹ d)·opacity; blending composites back to front with premultiplied colour into an RGBA8 target.
// Colour is the SH DC term only.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/render/camera.h"
#include "engine/render/frame.h"
#include "engine/render/gl_context.h"
#include "engine/scene/gaussian_cloud.h"

namespace skytopia::bench {

class NaiveSplatGl {
 public:
  /// Uploads `cloud`. Throws core::InputError when no OpenGL 4.5 context can be made.
  explicit NaiveSplatGl(const scene::GaussianCloud& cloud);

  render::Frame render(const render::Camera& camera);

  const render::GlContext& context() const { return context_; }

 private:
  void resize_target(int width, int height);

  // Every GL object below belongs to context_ and is deleted with it.
  render::GlContext context_;
  unsigned program_ = 0, vao_ = 0;
  unsigned gaussians_ = 0, gaussian_texture_ = 0;  ///< [n][4] RGBA32F texels, as a buffer texture
  unsigned order_buffer_ = 0;                      ///< [n] uint instance attribute
  unsigned framebuffer_ = 0, color_ = 0;           ///< RGBA8 renderbuffer
  int width_ = 0, height_ = 0;

  std::vector<Eigen::Vector3f> positions_;
  // Per-frame scratch for the counting sort, kept between frames.
  std::vector<float> depth_;
  std::vector<uint32_t> in_front_, order_, bucket_start_;
  std::vector<uint16_t> bucket_;
};

}  // namespace skytopia::bench
