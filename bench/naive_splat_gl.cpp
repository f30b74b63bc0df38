#include "bench/naive_splat_gl.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/error.h"
#include "engine/render/splat.h"

namespace skytopia::bench {
namespace {

constexpr int kBuckets = 1 << 16;  // 16-bit depth, as the browser viewers sort

constexpr const char* kVertexSource = R"(#version 450 core
layout(location = 0) in uint index;  // per instance, back to front
layout(binding = 0) uniform samplerBuffer gaussians;  // 4 texels per Gaussian
layout(location = 0) uniform vec4 view[3];            // rows of [R | t], camera_from_world
layout(location = 3) uniform vec4 intrinsics;         // fx, fy, cx, cy
layout(location = 4) uniform vec2 image_size;

flat out vec2 v_center;
flat out vec3 v_conic;
flat out vec4 v_color;

void main() {
  int base = int(index) * 4;
  vec3 mean = texelFetch(gaussians, base).xyz;
  vec4 ca = texelFetch(gaussians, base + 1);  // covariance xx, xy, xz, yy
  vec4 cb = texelFetch(gaussians, base + 2);  // covariance yz, zz
  v_color = texelFetch(gaussians, base + 3);  // rgb, opacity
  gl_Position = vec4(0.0, 0.0, 2.0, 1.0);     // outside the clip volume: nothing drawn

  vec3 t = vec3(dot(view[0].xyz, mean) + view[0].w, dot(view[1].xyz, mean) + view[1].w,
                dot(view[2].xyz, mean) + view[2].w);
  float fx = intrinsics.x, fy = intrinsics.y;
  vec2 center = vec2(fx * t.x / t.z + intrinsics.z, fy * t.y / t.z + intrinsics.w);
  // The viewers' cull: centres beyond 1.2x the image are dropped.
  vec2 ndc = 2.0 * (center + 0.5) / image_size - 1.0;
  if (any(greaterThan(abs(ndc), vec2(1.2)))) return;

  mat3 w = transpose(mat3(view[0].xyz, view[1].xyz, view[2].xyz));
  mat3 j = transpose(mat3(fx / t.z, 0.0, -fx * t.x / (t.z * t.z),
                          0.0, fy / t.z, -fy * t.y / (t.z * t.z),
                          0.0, 0.0, 0.0));
  mat3 sigma = mat3(ca.x, ca.y, ca.z, ca.y, ca.w, cb.x, ca.z, cb.x, cb.y);
  mat3 m = j * w;
  mat3 cov = m * sigma * transpose(m);
  float a = cov[0][0] + 0.3, b = cov[0][1], c = cov[1][1] + 0.3;
  float det = a * c - b * b;
  if (det <= 0.0) return;
  v_conic = vec3(c, -b, a) / det;
  float mid = 0.5 * (a + c);
  float radius = 3.0 * sqrt(mid + sqrt(max(0.1, mid * mid - det)));

  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1)) * 2.0 - 1.0;
  vec2 pixel = center + corner * radius;
  gl_Position = vec4(2.0 * (pixel + 0.5) / image_size - 1.0, 0.0, 1.0);
  v_center = center;
}
)";

constexpr const char* kFragmentSource = R"(#version 450 core
flat in vec2 v_center;
flat in vec3 v_conic;
flat in vec4 v_color;
layout(location = 0) out vec4 out_color;

void main() {
  vec2 d = v_center - (gl_FragCoord.xy - 0.5);
  float power = -0.5 * (v_conic.x * d.x * d.x + v_conic.z * d.y * d.y) - v_conic.y * d.x * d.y;
  if (power > 0.0) discard;
  float alpha = min(0.99, v_color.a * exp(power));
  if (alpha < 1.0 / 255.0) discard;
  out_color = vec4(v_color.rgb * alpha, alpha);
}
)";

}  // namespace

NaiveSplatGl::NaiveSplatGl(const scene::GaussianCloud& cloud) : positions_(cloud.positions) {
  SKY_DEMAND(cloud.consistent());
  render::GlContext::Current current(context_);
  program_ = render::link_program(
      {{GL_VERTEX_SHADER, kVertexSource}, {GL_FRAGMENT_SHADER, kFragmentSource}});

  const size_t n = cloud.size();
  std::vector<float> texels(std::max<size_t>(n, 1) * 16, 0.f);
  for (size_t i = 0; i < n; ++i) {
    float* t = &texels[i * 16];
    std::copy(cloud.positions[i].data(), cloud.positions[i].data() + 3, t);
    float cov[6];
    render::covariance_3d(cloud.scales[i], cloud.rotations[i], cov);
    std::copy(cov, cov + 6, t + 4);
    const float* dc = cloud.sh_of(i);
    for (int c = 0; c < 3; ++c) t[12 + c] = std::max(0.f, 0.5f + scene::kShC0 * dc[c]);
    t[15] = cloud.opacities[i];
  }
  glCreateBuffers(1, &gaussians_);
  glNamedBufferStorage(gaussians_, static_cast<GLsizeiptr>(texels.size() * sizeof(float)),
                       texels.data(), 0);
  glCreateTextures(GL_TEXTURE_BUFFER, 1, &gaussian_texture_);
  glTextureBuffer(gaussian_texture_, GL_RGBA32F, gaussians_);

  glCreateBuffers(1, &order_buffer_);
  glNamedBufferStorage(order_buffer_, static_cast<GLsizeiptr>(std::max<size_t>(n, 1) * 4), nullptr,
                       GL_DYNAMIC_STORAGE_BIT);
  glCreateVertexArrays(1, &vao_);
  glVertexArrayVertexBuffer(vao_, 0, order_buffer_, 0, sizeof(uint32_t));
  glVertexArrayBindingDivisor(vao_, 0, 1);
  glVertexArrayAttribIFormat(vao_, 0, 1, GL_UNSIGNED_INT, 0);
  glVertexArrayAttribBinding(vao_, 0, 0);
  glEnableVertexArrayAttrib(vao_, 0);

  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);  // back to front, premultiplied
  glDisable(GL_DEPTH_TEST);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  render::check_gl("NaiveSplatGl setup");
}

void NaiveSplatGl::resize_target(int width, int height) {
  if (width == width_ && height == height_) return;
  if (framebuffer_ != 0) {
    glDeleteFramebuffers(1, &framebuffer_);
    glDeleteRenderbuffers(1, &color_);
  }
  glCreateRenderbuffers(1, &color_);
  glNamedRenderbufferStorage(color_, GL_RGBA8, width, height);
  glCreateFramebuffers(1, &framebuffer_);
  glNamedFramebufferRenderbuffer(framebuffer_, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
  SKY_DEMAND(glCheckNamedFramebufferStatus(framebuffer_, GL_FRAMEBUFFER) ==
             GL_FRAMEBUFFER_COMPLETE);
  width_ = width;
  height_ = height;
}

render::Frame NaiveSplatGl::render(const render::Camera& camera) {
  const render::Intrinsics& k = camera.intrinsics();
  SKY_DEMAND(k.width > 0 && k.height > 0);
  render::GlContext::Current current(context_);
  resize_target(k.width, k.height);

  // View depth of every Gaussian; those in front are counting-sorted far to near.
  const Eigen::Isometry3f& view = camera.camera_from_world();
  const Eigen::RowVector3f z_row = view.linear().row(2);
  const float z0 = view.translation().z();
  const size_t n = positions_.size();
  depth_.resize(n);
  in_front_.clear();
  float near = std::numeric_limits<float>::infinity(), far = -near;
  for (size_t i = 0; i < n; ++i) {
    depth_[i] = z_row.dot(positions_[i]) + z0;
    if (depth_[i] <= render::kNearZ) continue;
    in_front_.push_back(static_cast<uint32_t>(i));
    near = std::min(near, depth_[i]);
    far = std::max(far, depth_[i]);
  }
  const size_t m = in_front_.size();
  const float scale = far > near ? (kBuckets - 1) / (far - near) : 0.f;
  bucket_.resize(m);
  bucket_start_.assign(kBuckets + 1, 0);
  for (size_t i = 0; i < m; ++i) {
    const float d = depth_[in_front_[i]];
    bucket_[i] = static_cast<uint16_t>(kBuckets - 1 - static_cast<int>((d - near) * scale));
    ++bucket_start_[bucket_[i] + 1u];
  }
  for (int b = 0; b < kBuckets; ++b) bucket_start_[b + 1] += bucket_start_[b];
  order_.resize(m);
  for (size_t i = 0; i < m; ++i) order_[bucket_start_[bucket_[i]]++] = in_front_[i];
  glNamedBufferSubData(order_buffer_, 0, static_cast<GLsizeiptr>(m * sizeof(uint32_t)),
                       order_.data());

  const Eigen::Matrix<float, 3, 4, Eigen::RowMajor> rows = view.matrix().topRows<3>();
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  glViewport(0, 0, k.width, k.height);
  const float black[4] = {0.f, 0.f, 0.f, 0.f};
  glClearNamedFramebufferfv(framebuffer_, GL_COLOR, 0, black);
  glUseProgram(program_);
  glUniform4fv(0, 3, rows.data());
  glUniform4f(3, k.fx, k.fy, k.cx, k.cy);
  glUniform2f(4, static_cast<float>(k.width), static_cast<float>(k.height));
  glBindTextureUnit(0, gaussian_texture_);
  glBindVertexArray(vao_);
  if (m > 0) glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(m));

  // Framebuffer row v is image row v (the vertex shader does not flip y), so rows read in order.
  render::Frame frame = render::Frame::sized(k.width, k.height, false, false);
  glReadPixels(0, 0, k.width, k.height, GL_RGB, GL_UNSIGNED_BYTE, frame.rgb.data());
  render::check_gl("NaiveSplatGl::render");
  return frame;
}

}  // namespace skytopia::bench
