#include "engine/render/gl_renderer.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

#include "engine/core/error.h"
#include "engine/render/splat.h"

namespace skytopia::render {
namespace {

constexpr int kPreprocessGroup = 256;  // invocations per work group of the preprocess shader
constexpr int kSortGroup = 256;        // compare-swaps per work group of a global sort step
constexpr int kSortBlock = 1024;       // keys sorted in shared memory by one work group

// Storage buffer bindings, shared by every program (the shaders spell the numbers out).
enum Binding : GLuint {
  kGaussians = 0,  // vec4 [n]: mean xyz, opacity
  kCovariances,    // float [n][6]: covariance_3d's layout
  kSh,             // float [n][sh_stride]
  kSplats,         // Splat [n]
  kKeys,           // float [sort length]: camera depth of the visible splats, then +inf
  kValues,         // uint [sort length]: their Gaussian indices
  kCounter,        // uint: visible splats so far, the next free sort slot
};

// The constants of splat.h, printed so that they round-trip exactly into GLSL.
std::string glsl_prelude() {
  char text[2048];
  std::snprintf(text, sizeof text,
                "#version 450 core\n"
                "const float kNearZ = %.9g;\n"
                "const float kFrustumClamp = %.9g;\n"
                "const float kDilation = %.9g;\n"
                "const float kExtentSigmas = %.9g;\n"
                "const float kMinAlpha = %.9g;\n"
                "const float kMaxAlpha = %.9g;\n"
                "const int kTileSize = %d;\n"
                "const uint kPreprocessGroup = %du;\n"
                "const uint kSortGroup = %du;\n"
                "const uint kSortBlock = %du;\n"
                "struct Splat {\n"
                "  vec4 center_depth_opacity;  // pixel x, y; camera z; opacity\n"
                "  vec4 conic;                 // a, b, c of the inverse 2D covariance\n"
                "  vec4 color;                 // rgb\n"
                "  ivec4 rect;                 // pixels [x0, x1) x [y0, y1)\n"
                "};\n",
                kNearZ, kFrustumClamp, kDilation, kExtentSigmas, kMinAlpha, kMaxAlpha, kTileSize,
                kPreprocessGroup, kSortGroup, kSortBlock);
  return text;
}

// One invocation per Gaussian: project() + tile_rect() + sh_color() of splat.h, line by line.
constexpr const char* kPreprocessSource = R"(
layout(local_size_x = kPreprocessGroup) in;
layout(std430, binding = 0) readonly buffer Gaussians { vec4 mean_opacity[]; };
layout(std430, binding = 1) readonly buffer Covariances { float cov3[]; };
layout(std430, binding = 2) readonly buffer Sh { float sh[]; };
layout(std430, binding = 3) writeonly buffer Splats { Splat splats[]; };
layout(std430, binding = 4) writeonly buffer Keys { float keys[]; };
layout(std430, binding = 5) writeonly buffer Values { uint values[]; };
layout(std430, binding = 6) buffer Counter { uint visible; };

layout(location = 0) uniform vec4 view[3];  // rows of [R | t], camera_from_cloud
layout(location = 3) uniform vec4 intrinsics;  // fx, fy, cx, cy
layout(location = 4) uniform vec2 tan_half_fov;
layout(location = 5) uniform ivec2 image_size;
layout(location = 6) uniform ivec2 tiles;
layout(location = 7) uniform vec3 camera_position;  // cloud frame
layout(location = 8) uniform uint count;
layout(location = 9) uniform int sh_degree;
layout(location = 10) uniform uint sh_stride;

const float c0 = 0.28209479177387814;
const float c1 = 0.4886025119029199;
const float c2[5] = float[5](1.0925484305920792, -1.0925484305920792, 0.31539156525252005,
                             -1.0925484305920792, 0.5462742152960396);
const float c3[7] = float[7](-0.5900435899266435, 2.890611442640554, -0.4570457994644658,
                             0.3731763325901154, -0.4570457994644658, 1.445305721320277,
                             -0.5900435899266435);

vec3 sh_color(uint base, vec3 dir) {
  float basis[16];
  basis[0] = c0;
  int n = 1;
  if (sh_degree > 0) {
    float x = dir.x, y = dir.y, z = dir.z;
    basis[1] = -c1 * y;
    basis[2] = c1 * z;
    basis[3] = -c1 * x;
    n = 4;
    if (sh_degree > 1) {
      float xx = x * x, yy = y * y, zz = z * z, xy = x * y, yz = y * z, xz = x * z;
      basis[4] = c2[0] * xy;
      basis[5] = c2[1] * yz;
      basis[6] = c2[2] * (2.0 * zz - xx - yy);
      basis[7] = c2[3] * xz;
      basis[8] = c2[4] * (xx - yy);
      n = 9;
      if (sh_degree > 2) {
        basis[9] = c3[0] * y * (3.0 * xx - yy);
        basis[10] = c3[1] * xy * z;
        basis[11] = c3[2] * y * (4.0 * zz - xx - yy);
        basis[12] = c3[3] * z * (2.0 * zz - 3.0 * xx - 3.0 * yy);
        basis[13] = c3[4] * x * (4.0 * zz - xx - yy);
        basis[14] = c3[5] * z * (xx - yy);
        basis[15] = c3[6] * x * (xx - 3.0 * yy);
        n = 16;
      }
    }
  }
  vec3 color = vec3(0.0);
  for (int i = 0; i < n; ++i) {
    uint k = base + uint(i) * 3u;
    color += basis[i] * vec3(sh[k], sh[k + 1u], sh[k + 2u]);
  }
  return max(color + vec3(0.5), vec3(0.0));
}

// False when culled; otherwise fills `s`.
bool preprocess(uint i, out Splat s) {
  vec4 mo = mean_opacity[i];
  // alpha = min(0.99, o * e^power) <= o, so a Gaussian fainter than 1/255 never shows.
  if (mo.w < kMinAlpha) return false;
  vec3 p = mo.xyz;
  float tx0 = view[0].x * p.x + view[0].y * p.y + view[0].z * p.z + view[0].w;
  float ty0 = view[1].x * p.x + view[1].y * p.y + view[1].z * p.z + view[1].w;
  float tz = view[2].x * p.x + view[2].y * p.y + view[2].z * p.z + view[2].w;
  // isinf: non-finite means (which the readers reject) must not reach the sort as visible.
  if (tz <= kNearZ || isinf(tz) || isnan(tz)) return false;

  float fx = intrinsics.x, fy = intrinsics.y;
  float lim_x = kFrustumClamp * tan_half_fov.x;
  float lim_y = kFrustumClamp * tan_half_fov.y;
  float tx = min(lim_x, max(-lim_x, tx0 / tz)) * tz;
  float ty = min(lim_y, max(-lim_y, ty0 / tz)) * tz;

  // T = J W: the Jacobian of the perspective map at t, times the view rotation.
  float j00 = fx / tz, j02 = -(fx * tx) / (tz * tz);
  float j11 = fy / tz, j12 = -(fy * ty) / (tz * tz);
  vec3 t0 = j00 * view[0].xyz + j02 * view[2].xyz;
  vec3 t1 = j11 * view[1].xyz + j12 * view[2].xyz;
  // cov2 = T Sigma T^T.
  uint c6 = i * 6u;
  float s00 = cov3[c6], s01 = cov3[c6 + 1u], s02 = cov3[c6 + 2u], s11 = cov3[c6 + 3u],
        s12 = cov3[c6 + 4u], s22 = cov3[c6 + 5u];
  vec3 u0 = vec3(s00 * t0.x + s01 * t0.y + s02 * t0.z,
                 s01 * t0.x + s11 * t0.y + s12 * t0.z,
                 s02 * t0.x + s12 * t0.y + s22 * t0.z);
  vec3 u1 = vec3(s00 * t1.x + s01 * t1.y + s02 * t1.z,
                 s01 * t1.x + s11 * t1.y + s12 * t1.z,
                 s02 * t1.x + s12 * t1.y + s22 * t1.z);
  float a = t0.x * u0.x + t0.y * u0.y + t0.z * u0.z + kDilation;
  float b = t0.x * u1.x + t0.y * u1.y + t0.z * u1.z;
  float c = t1.x * u1.x + t1.y * u1.y + t1.z * u1.z + kDilation;

  float det = a * c - b * b;
  if (det == 0.0) return false;
  float det_inv = 1.0 / det;
  s.conic = vec4(c * det_inv, -b * det_inv, a * det_inv, 0.0);

  float mid = 0.5 * (a + c);
  float root = sqrt(max(0.1, mid * mid - det));
  float lambda = max(mid + root, mid - root);
  int radius = int(ceil(kExtentSigmas * sqrt(lambda)));
  float x = fx * tx0 / tz + intrinsics.z;
  float y = fy * ty0 / tz + intrinsics.w;

  // tile_rect()
  float r = float(radius);
  float t = float(kTileSize);
  ivec2 lo = clamp(ivec2(int((x - r) / t), int((y - r) / t)), ivec2(0), tiles);
  ivec2 hi = clamp(ivec2(int((x + r + t - 1.0) / t), int((y + r + t - 1.0) / t)), ivec2(0), tiles);
  if (hi.x <= lo.x || hi.y <= lo.y) return false;

  vec3 dir = p - camera_position;
  s.color = vec4(sh_color(i * sh_stride, dir / length(dir)), 0.0);
  s.center_depth_opacity = vec4(x, y, tz, mo.w);
  // The quad covers the tile rect in pixels, cut to the box where alpha can reach 1/255 as in the
  // CPU backend: the fragment shader would discard every pixel outside it.
  float q = 2.0 * log(mo.w / kMinAlpha);
  vec2 reach = det > 0.0 ? sqrt(q * vec2(a, c)) + 0.01 : vec2(1e9);
  ivec2 box_lo = ivec2(ceil(vec2(x, y) - reach));
  ivec2 box_hi = ivec2(floor(vec2(x, y) + reach)) + 1;
  s.rect = ivec4(max(lo * kTileSize, box_lo), min(min(hi * kTileSize, image_size), box_hi));
  return true;
}

// Visible splats take the sort slots in whatever order the atomic hands them out; the sort by
// (depth, index) makes the order deterministic again.
void main() {
  uint i = gl_GlobalInvocationID.x;
  Splat s;
  if (i >= count || !preprocess(i, s)) return;
  splats[i] = s;
  uint slot = atomicAdd(visible, 1u);
  keys[slot] = s.center_depth_opacity.z;
  values[slot] = i;
}
)";

// Bitonic sort of (key, value) pairs, ascending by key then value. The lower element of pair `t`
// for partner distance j is i = 2j·floor(t / j) + t mod j; a pair sorts ascending when i's bit k
// is clear.
constexpr const char* kSortCommonSource = R"(
layout(std430, binding = 4) buffer Keys { float keys[]; };
layout(std430, binding = 5) buffer Values { uint values[]; };

bool after(float ka, uint va, float kb, uint vb) { return ka > kb || (ka == kb && va > vb); }
)";

// One compare-swap step over all keys, for partner distances too large for shared memory.
constexpr const char* kSortGlobalSource = R"(
layout(local_size_x = kSortGroup) in;
layout(location = 0) uniform uint k;
layout(location = 1) uniform uint j;

void main() {
  uint t = gl_GlobalInvocationID.x;
  uint i = 2u * j * (t / j) + t % j;
  uint l = i + j;
  bool ascending = (i & k) == 0u;
  float ki = keys[i], kl = keys[l];
  uint vi = values[i], vl = values[l];
  if (after(ki, vi, kl, vl) == ascending) {
    keys[i] = kl;
    keys[l] = ki;
    values[i] = vl;
    values[l] = vi;
  }
}
)";

// All steps with partner distance < kSortBlock, in shared memory: with k_merge == 0 the whole sort
// of each block (k = 2 .. kSortBlock), otherwise the end of merge stage k_merge.
constexpr const char* kSortLocalSource = R"(
layout(local_size_x = kSortBlock / 2u) in;
layout(location = 0) uniform uint k_merge;

shared float sk[kSortBlock];
shared uint sv[kSortBlock];

void step(uint base, uint t, uint k, uint j) {
  uint i = 2u * j * (t / j) + t % j;
  uint l = i + j;
  bool ascending = ((base + i) & k) == 0u;
  if (after(sk[i], sv[i], sk[l], sv[l]) == ascending) {
    float kk = sk[i];
    sk[i] = sk[l];
    sk[l] = kk;
    uint vv = sv[i];
    sv[i] = sv[l];
    sv[l] = vv;
  }
  memoryBarrierShared();
  barrier();
}

void main() {
  uint base = gl_WorkGroupID.x * kSortBlock;
  uint t = gl_LocalInvocationID.x;
  uint half_block = kSortBlock / 2u;
  sk[t] = keys[base + t];
  sv[t] = values[base + t];
  sk[t + half_block] = keys[base + t + half_block];
  sv[t + half_block] = values[base + t + half_block];
  memoryBarrierShared();
  barrier();
  if (k_merge == 0u) {
    for (uint k = 2u; k <= kSortBlock; k <<= 1u) {
      for (uint j = k >> 1u; j > 0u; j >>= 1u) step(base, t, k, j);
    }
  } else {
    for (uint j = half_block; j > 0u; j >>= 1u) step(base, t, k_merge, j);
  }
  keys[base + t] = sk[t];
  values[base + t] = sv[t];
  keys[base + t + half_block] = sk[t + half_block];
  values[base + t + half_block] = sv[t + half_block];
}
)";

// One quad per visible splat, in depth order, over its tile rectangle. Framebuffer row v is image
// row v (row 0 at the top), so the readback needs no flip.
constexpr const char* kDrawVertexSource = R"(
layout(std430, binding = 3) readonly buffer Splats { Splat splats[]; };
layout(std430, binding = 5) readonly buffer Values { uint values[]; };
layout(location = 0) uniform vec2 image_size;

flat out vec4 v_center_depth_opacity;
flat out vec3 v_conic;
flat out vec3 v_color;

void main() {
  Splat s = splats[values[gl_InstanceID]];
  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1));  // a triangle strip
  vec2 pixel = mix(vec2(s.rect.xy), vec2(s.rect.zw), corner);
  gl_Position = vec4(2.0 * pixel / image_size - 1.0, 0.0, 1.0);
  v_center_depth_opacity = s.center_depth_opacity;
  v_conic = s.conic.xyz;
  v_color = s.color.rgb;
}
)";

// splat_alpha() at the pixel centre, premultiplied for front-to-back blending.
constexpr const char* kDrawFragmentSource = R"(
flat in vec4 v_center_depth_opacity;
flat in vec3 v_conic;
flat in vec3 v_color;
layout(location = 0) out vec4 out_color;
layout(location = 1) out vec4 out_depth;

void main() {
  vec2 d = v_center_depth_opacity.xy - (gl_FragCoord.xy - 0.5);  // pixel centres at integers
  float power = -0.5 * (v_conic.x * d.x * d.x + v_conic.z * d.y * d.y) - v_conic.y * d.x * d.y;
  if (power > 0.0) discard;
  float alpha = min(kMaxAlpha, v_center_depth_opacity.w * exp(power));
  if (alpha < kMinAlpha) discard;
  out_color = vec4(v_color * alpha, alpha);
  out_depth = vec4(v_center_depth_opacity.z * alpha, 0.0, 0.0, alpha);
}
)";

GLint gl_integer(GLenum name) {
  GLint value = 0;
  glGetIntegerv(name, &value);
  return value;
}

GLint64 gl_integer64(GLenum name) {
  GLint64 value = 0;
  glGetInteger64v(name, &value);
  return value;
}

// Replaces `*buffer` by a new one of `bytes` bytes holding `data` (or undefined contents).
void reallocate(GLuint* buffer, size_t bytes, const void* data) {
  if (*buffer != 0) glDeleteBuffers(1, buffer);
  glCreateBuffers(1, buffer);
  // A zero-sized store cannot be bound, so every buffer has room for at least one vec4.
  glNamedBufferData(*buffer, static_cast<GLsizeiptr>(std::max<size_t>(bytes, 16)), nullptr,
                    data != nullptr ? GL_STATIC_DRAW : GL_DYNAMIC_COPY);
  if (data != nullptr && bytes > 0) {
    glNamedBufferSubData(*buffer, 0, static_cast<GLsizeiptr>(bytes), data);
  }
}

}  // namespace

GlRenderer::GlRenderer() {
  GlContext::Current current(context_);
  if (gl_integer(GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS) < 2) {
    throw core::InputError("--renderer gl",
                           context_.gl_renderer() + " has no storage buffers in vertex shaders");
  }
  const std::string prelude = glsl_prelude();
  const std::string preprocess = prelude + kPreprocessSource;
  const std::string sort_global = prelude + kSortCommonSource + kSortGlobalSource;
  const std::string sort_local = prelude + kSortCommonSource + kSortLocalSource;
  const std::string vertex = prelude + kDrawVertexSource;
  const std::string fragment = prelude + kDrawFragmentSource;
  preprocess_ = link_program({{GL_COMPUTE_SHADER, preprocess.c_str()}});
  sort_global_ = link_program({{GL_COMPUTE_SHADER, sort_global.c_str()}});
  sort_local_ = link_program({{GL_COMPUTE_SHADER, sort_local.c_str()}});
  draw_ =
      link_program({{GL_VERTEX_SHADER, vertex.c_str()}, {GL_FRAGMENT_SHADER, fragment.c_str()}});

  glCreateVertexArrays(1, &vao_);  // the quads come from gl_VertexID; core GL still needs one
  glCreateBuffers(1, &counter_);
  glNamedBufferData(counter_, sizeof(GLuint), nullptr, GL_DYNAMIC_READ);
  // Front to back with premultiplied colour: C += T·α·c and 1 − T += T·α, T being 1 − dst.a.
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE_MINUS_DST_ALPHA, GL_ONE);
  glDisable(GL_DEPTH_TEST);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  check_gl("GlRenderer setup");
}

void GlRenderer::set_cloud(const scene::GaussianCloud& cloud,
                           const scene::Transform& world_from_cloud) {
  SKY_DEMAND(cloud.consistent());
  GlContext::Current current(context_);
  n_ = cloud.size();
  sh_degree_ = cloud.sh_degree;
  sh_stride_ = cloud.sh_stride();
  world_from_cloud_ = world_from_cloud;
  sort_capacity_ = kSortBlock;
  while (sort_capacity_ < n_) sort_capacity_ *= 2;

  // The largest store is the SH or the splats; one dispatch covers every sort slot.
  const GLint64 max_block = gl_integer64(GL_MAX_SHADER_STORAGE_BLOCK_SIZE);
  GLint max_groups = 0;
  glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_COUNT, 0, &max_groups);
  const size_t largest =
      n_ * std::max<size_t>(sizeof(float) * static_cast<size_t>(sh_stride_), 16 * sizeof(float));
  if (static_cast<GLint64>(largest) > max_block ||
      sort_capacity_ / kPreprocessGroup > static_cast<size_t>(max_groups)) {
    throw core::InputError("--renderer gl", std::to_string(n_) +
                                                " Gaussians exceed the limits of " +
                                                context_.gl_renderer() + " (storage blocks of " +
                                                std::to_string(max_block >> 20) + " MiB, " +
                                                std::to_string(max_groups) + " work groups)");
  }

  std::vector<float> mean_opacity(n_ * 4), covariances(n_ * 6);
  for (size_t i = 0; i < n_; ++i) {
    std::copy(cloud.positions[i].data(), cloud.positions[i].data() + 3, &mean_opacity[i * 4]);
    mean_opacity[i * 4 + 3] = cloud.opacities[i];
    covariance_3d(cloud.scales[i], cloud.rotations[i], &covariances[i * 6]);
  }
  reallocate(&gaussians_, mean_opacity.size() * sizeof(float), mean_opacity.data());
  reallocate(&covariances_, covariances.size() * sizeof(float), covariances.data());
  reallocate(&sh_, cloud.sh.size() * sizeof(float), cloud.sh.data());
  reallocate(&splats_, n_ * 16 * sizeof(float), nullptr);
  reallocate(&keys_, sort_capacity_ * sizeof(float), nullptr);
  reallocate(&values_, sort_capacity_ * sizeof(GLuint), nullptr);
  check_gl("GlRenderer::set_cloud");
}

void GlRenderer::resize_target(int width, int height) {
  if (width == width_ && height == height_) return;
  const GLint max_size =
      std::min(gl_integer(GL_MAX_TEXTURE_SIZE), gl_integer(GL_MAX_RENDERBUFFER_SIZE));
  if (width > max_size || height > max_size) {
    throw core::InputError("--renderer gl", "image " + std::to_string(width) + "x" +
                                                std::to_string(height) + " exceeds " +
                                                std::to_string(max_size) + " pixels a side");
  }
  if (framebuffer_ != 0) {
    glDeleteFramebuffers(1, &framebuffer_);
    glDeleteTextures(1, &color_);
    glDeleteTextures(1, &depth_);
  }
  glCreateTextures(GL_TEXTURE_2D, 1, &color_);
  glTextureStorage2D(color_, 1, GL_RGBA32F, width, height);
  glCreateTextures(GL_TEXTURE_2D, 1, &depth_);
  glTextureStorage2D(depth_, 1, GL_RGBA32F, width, height);
  glCreateFramebuffers(1, &framebuffer_);
  glNamedFramebufferTexture(framebuffer_, GL_COLOR_ATTACHMENT0, color_, 0);
  glNamedFramebufferTexture(framebuffer_, GL_COLOR_ATTACHMENT1, depth_, 0);
  const GLenum status = glCheckNamedFramebufferStatus(framebuffer_, GL_FRAMEBUFFER);
  SKY_DEMAND(status == GL_FRAMEBUFFER_COMPLETE);
  width_ = width;
  height_ = height;
  color_pixels_.resize(static_cast<size_t>(width) * static_cast<size_t>(height) * 4);
  depth_pixels_.resize(static_cast<size_t>(width) * static_cast<size_t>(height));
  check_gl("GlRenderer::resize_target");
}

void GlRenderer::sort_keys(GLuint length) {
  const GLuint blocks = length / kSortBlock;
  const GLuint pair_groups = length / 2 / kSortGroup;
  glUseProgram(sort_local_);
  glUniform1ui(0, 0u);
  glDispatchCompute(blocks, 1, 1);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  for (GLuint k = 2 * kSortBlock; k <= length; k *= 2) {
    glUseProgram(sort_global_);
    glUniform1ui(0, k);
    for (GLuint j = k / 2; j >= static_cast<GLuint>(kSortBlock); j /= 2) {
      glUniform1ui(1, j);
      glDispatchCompute(pair_groups, 1, 1);
      glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    }
    glUseProgram(sort_local_);
    glUniform1ui(0, k);
    glDispatchCompute(blocks, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  }
}

Frame GlRenderer::render(const Camera& camera, const RenderOptions& options) {
  const Intrinsics& k = camera.intrinsics();
  SKY_DEMAND(k.width > 0 && k.height > 0);
  GlContext::Current current(context_);
  resize_target(k.width, k.height);

  const GLenum draw_buffers[2] = {GL_COLOR_ATTACHMENT0,
                                  options.depth ? GLenum{GL_COLOR_ATTACHMENT1} : GLenum{GL_NONE}};
  glNamedFramebufferDrawBuffers(framebuffer_, 2, draw_buffers);
  const float zero[4] = {0.f, 0.f, 0.f, 0.f};
  glClearNamedFramebufferfv(framebuffer_, GL_COLOR, 0, zero);
  if (options.depth) glClearNamedFramebufferfv(framebuffer_, GL_COLOR, 1, zero);
  const CloudView view = cloud_view(camera, world_from_cloud_);

  GLuint visible = 0;
  if (n_ > 0) {
    glNamedBufferSubData(counter_, 0, sizeof visible, &visible);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kGaussians, gaussians_);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kCovariances, covariances_);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSh, sh_);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kSplats, splats_);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kKeys, keys_);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kValues, values_);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kCounter, counter_);
    const int tiles_x = (k.width + kTileSize - 1) / kTileSize;
    const int tiles_y = (k.height + kTileSize - 1) / kTileSize;
    glUseProgram(preprocess_);
    glUniform4fv(0, 3, view.view.m);
    glUniform4f(3, k.fx, k.fy, k.cx, k.cy);
    glUniform2f(4, k.tan_half_fov_x(), k.tan_half_fov_y());
    glUniform2i(5, k.width, k.height);
    glUniform2i(6, tiles_x, tiles_y);
    glUniform3fv(7, 1, view.camera_position.data());
    glUniform1ui(8, static_cast<GLuint>(n_));
    glUniform1i(9, sh_degree_);
    glUniform1ui(10, static_cast<GLuint>(sh_stride_));
    glDispatchCompute(static_cast<GLuint>((n_ + kPreprocessGroup - 1) / kPreprocessGroup), 1, 1);
    // Reading the count back waits for the preprocess, but lets the sort skip the culled.
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    glGetNamedBufferSubData(counter_, 0, sizeof visible, &visible);
  }
  if (visible > 0) {
    GLuint length = kSortBlock;
    while (length < visible) length *= 2;
    const float inf = std::numeric_limits<float>::infinity();
    const GLuint last = std::numeric_limits<GLuint>::max();
    const GLintptr offset = static_cast<GLintptr>(visible) * 4;
    const GLsizeiptr padding = static_cast<GLsizeiptr>(length - visible) * 4;
    glClearNamedBufferSubData(keys_, GL_R32F, offset, padding, GL_RED, GL_FLOAT, &inf);
    glClearNamedBufferSubData(values_, GL_R32UI, offset, padding, GL_RED_INTEGER, GL_UNSIGNED_INT,
                              &last);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    sort_keys(length);

    // INRIA stops a pixel once T·(1 − α) would fall below kMinTransmittance and drops that last
    // contribution; blending cannot stop, so here the pixel takes every later splat as well. What
    // it adds is at most the T it had left, T < 1e-4 / (1 − α) ≤ 0.01 with α ≤ 0.99, and usually
    // far less (well under one 8-bit step when the stopping splat is not near-opaque).
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
    glViewport(0, 0, k.width, k.height);
    glUseProgram(draw_);
    glUniform2f(0, static_cast<float>(k.width), static_cast<float>(k.height));
    glBindVertexArray(vao_);
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(visible));
  }
  check_gl("GlRenderer::render");

  Frame frame = Frame::sized(k.width, k.height, options.depth, options.alpha);
  const size_t pixels = frame.pixels();
  glNamedFramebufferReadBuffer(framebuffer_, GL_COLOR_ATTACHMENT0);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_);
  glReadPixels(0, 0, k.width, k.height, GL_RGBA, GL_FLOAT, color_pixels_.data());
  if (options.depth) {
    glNamedFramebufferReadBuffer(framebuffer_, GL_COLOR_ATTACHMENT1);
    glReadPixels(0, 0, k.width, k.height, GL_RED, GL_FLOAT, depth_pixels_.data());
  }
  check_gl("GlRenderer::render readback");

  for (size_t p = 0; p < pixels; ++p) {
    const float* c = &color_pixels_[p * 4];
    const float a = c[3];  // 1 − T
    for (int ch = 0; ch < 3; ++ch) {
      frame.rgb[p * 3 + static_cast<size_t>(ch)] =
          to_byte(c[ch] + (1.f - a) * options.background[ch]);
    }
    if (options.depth) frame.depth[p] = a > 1e-6f ? depth_pixels_[p] / a * view.depth_scale : 0.f;
    if (options.alpha) frame.alpha[p] = a;
  }
  return frame;
}

std::unique_ptr<Renderer> make_gl_renderer() { return std::make_unique<GlRenderer>(); }

}  // namespace skytopia::render
