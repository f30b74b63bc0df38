// The per-Gaussian steps of the INRIA forward pass (Kerbl et al. 2023,
// diff-gaussian-rasterization), in float as the CUDA code does them. Pure functions, shared by the
// CPU backend; the GL backend's shaders mirror them line by line, and reference_renderer.cpp
// re-derives them independently.
//
//   float cov[6];
//   render::covariance_3d(scale, rotation, cov);
//   render::Splat2d s;
//   if (render::project(view, k, mean, cov, &s)) color = render::sh_color(degree, sh, dir);
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "engine/render/camera.h"

namespace skytopia::render {

inline constexpr int kTileSize = 16;               ///< tiles are kTileSize × kTileSize pixels
inline constexpr float kNearZ = 0.2f;              ///< Gaussians with camera z ≤ this are culled
inline constexpr float kFrustumClamp = 1.3f;       ///< EWA Jacobian clamp, in units of tan(fov/2)
inline constexpr float kDilation = 0.3f;           ///< added to the 2D covariance's diagonal, px²
inline constexpr float kExtentSigmas = 3.f;        ///< screen radius in standard deviations
inline constexpr float kMinAlpha = 1.f / 255.f;    ///< weaker contributions are skipped
inline constexpr float kMaxAlpha = 0.99f;          ///< α is clamped to this
inline constexpr float kMinTransmittance = 1e-4f;  ///< a pixel stops once T would fall below this

/// A rigid transform as a row-major 3×4 matrix [R | t]: camera = R · p + t.
struct ViewMatrix {
  float m[12];
  static ViewMatrix from(const Eigen::Matrix3f& r, const Eigen::Vector3f& t) {
    ViewMatrix v;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) v.m[i * 4 + j] = r(i, j);
      v.m[i * 4 + 3] = t(i);
    }
    return v;
  }
};

/// Σ = R S Sᵀ Rᵀ for standard deviations `scale` and unit quaternion `q` (w, x, y, z), as its upper
/// triangle: xx, xy, xz, yy, yz, zz.
inline void covariance_3d(const Eigen::Vector3f& scale, const Eigen::Vector4f& q, float out[6]) {
  const float r = q[0], x = q[1], y = q[2], z = q[3];
  const float rot[3][3] = {
      {1.f - 2.f * (y * y + z * z), 2.f * (x * y - r * z), 2.f * (x * z + r * y)},
      {2.f * (x * y + r * z), 1.f - 2.f * (x * x + z * z), 2.f * (y * z - r * x)},
      {2.f * (x * z - r * y), 2.f * (y * z + r * x), 1.f - 2.f * (x * x + y * y)}};
  float m[3][3];  // M = R S
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[i][j] = rot[i][j] * scale[j];
  }
  auto dot = [&](int a, int b) {
    return m[a][0] * m[b][0] + m[a][1] * m[b][1] + m[a][2] * m[b][2];
  };
  out[0] = dot(0, 0);
  out[1] = dot(0, 1);
  out[2] = dot(0, 2);
  out[3] = dot(1, 1);
  out[4] = dot(1, 2);
  out[5] = dot(2, 2);
}

/// A Gaussian projected to the image.
struct Splat2d {
  float x = 0.f, y = 0.f;  ///< centre, pixels
  float conic[3] = {};     ///< inverse 2D covariance: a, b, c of [[a, b], [b, c]]
  float cov[3] = {};       ///< the 2D covariance itself (dilated): xx, xy, yy
  float depth = 0.f;       ///< camera z
  int radius = 0;          ///< ceil(3σ of the major axis), pixels
};

/// EWA splatting of one Gaussian with mean `p` and 3D covariance `cov3` (covariance_3d's layout).
/// False when it is culled: at or behind the near plane, or with a singular 2D covariance.
[[gnu::always_inline]] inline bool project(const ViewMatrix& view, const Intrinsics& k,
                                           const float p[3], const float cov3[6], Splat2d* out) {
  const float* v = view.m;
  const float tx0 = v[0] * p[0] + v[1] * p[1] + v[2] * p[2] + v[3];
  const float ty0 = v[4] * p[0] + v[5] * p[1] + v[6] * p[2] + v[7];
  const float tz = v[8] * p[0] + v[9] * p[1] + v[10] * p[2] + v[11];
  if (tz <= kNearZ) return false;

  const float lim_x = kFrustumClamp * k.tan_half_fov_x();
  const float lim_y = kFrustumClamp * k.tan_half_fov_y();
  const float tx = std::min(lim_x, std::max(-lim_x, tx0 / tz)) * tz;
  const float ty = std::min(lim_y, std::max(-lim_y, ty0 / tz)) * tz;

  // T = J W: the Jacobian of the perspective map at t, times the view rotation.
  const float j00 = k.fx / tz, j02 = -(k.fx * tx) / (tz * tz);
  const float j11 = k.fy / tz, j12 = -(k.fy * ty) / (tz * tz);
  float t0[3], t1[3];
  for (int c = 0; c < 3; ++c) {
    t0[c] = j00 * v[c] + j02 * v[8 + c];
    t1[c] = j11 * v[4 + c] + j12 * v[8 + c];
  }
  // cov2 = T Σ Tᵀ.
  const float s00 = cov3[0], s01 = cov3[1], s02 = cov3[2], s11 = cov3[3], s12 = cov3[4],
              s22 = cov3[5];
  const float u0[3] = {s00 * t0[0] + s01 * t0[1] + s02 * t0[2],
                       s01 * t0[0] + s11 * t0[1] + s12 * t0[2],
                       s02 * t0[0] + s12 * t0[1] + s22 * t0[2]};
  const float u1[3] = {s00 * t1[0] + s01 * t1[1] + s02 * t1[2],
                       s01 * t1[0] + s11 * t1[1] + s12 * t1[2],
                       s02 * t1[0] + s12 * t1[1] + s22 * t1[2]};
  const float a = t0[0] * u0[0] + t0[1] * u0[1] + t0[2] * u0[2] + kDilation;
  const float b = t0[0] * u1[0] + t0[1] * u1[1] + t0[2] * u1[2];
  const float c = t1[0] * u1[0] + t1[1] * u1[1] + t1[2] * u1[2] + kDilation;

  const float det = a * c - b * b;
  if (det == 0.f || !std::isfinite(det)) return false;  // the second for broken input only
  const float det_inv = 1.f / det;
  out->conic[0] = c * det_inv;
  out->conic[1] = -b * det_inv;
  out->conic[2] = a * det_inv;
  out->cov[0] = a;
  out->cov[1] = b;
  out->cov[2] = c;

  const float mid = 0.5f * (a + c);
  const float root = std::sqrt(std::max(0.1f, mid * mid - det));
  const float lambda = std::max(mid + root, mid - root);
  // (Capped far beyond any image so that the int conversion is always defined.)
  out->radius = static_cast<int>(std::ceil(std::min(kExtentSigmas * std::sqrt(lambda), 1e7f)));
  out->x = k.fx * tx0 / tz + k.cx;
  out->y = k.fy * ty0 / tz + k.cy;
  out->depth = tz;
  return true;
}

/// Tiles [x0, x1) × [y0, y1) that a splat's square of half-size `radius` touches, clamped to the
/// grid of tiles_x × tiles_y tiles; empty when it misses the image.
struct TileRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  int area() const { return empty() ? 0 : (x1 - x0) * (y1 - y0); }
};

inline TileRect tile_rect(float x, float y, int radius, int tiles_x, int tiles_y) {
  const float r = static_cast<float>(radius);
  const float t = static_cast<float>(kTileSize);
  // int((v) / t) clamped to [0, n], as INRIA's getRect; clamping first keeps the conversion
  // defined for splats far off the image.
  auto clamp = [t](float v, int n) {
    return static_cast<int>(std::min(static_cast<float>(n), std::max(0.f, v / t)));
  };
  TileRect rect;
  rect.x0 = clamp(x - r, tiles_x);
  rect.y0 = clamp(y - r, tiles_y);
  rect.x1 = clamp(x + r + t - 1.f, tiles_x);
  rect.y1 = clamp(y + r + t - 1.f, tiles_y);
  return rect;
}

/// A cheap, conservative test that a Gaussian misses the image, set up once per frame: misses()
/// is true only when project() would cull the Gaussian at the near plane or tile_rect() would come
/// out empty. The screen radius is bounded from the largest scale σ: sqrt(λ) ≤ G·σ/z + sqrt(0.62),
/// with G² = fx²(1 + lim_x²) + fy²(1 + lim_y²) bounding |J|²_F and 0.62 px² covering the dilation
/// and the sqrt(0.1) that INRIA's eigenvalue formula may add; multiplied through by z, each image
/// edge becomes one linear test with no division.
class ImageBound {
 public:
  ImageBound(const ViewMatrix& view, const Intrinsics& k, int tiles_x, int tiles_y)
      : view_(view), k_(k) {
    const float lx = kFrustumClamp * k.tan_half_fov_x(), ly = kFrustumClamp * k.tan_half_fov_y();
    reach_per_sigma_ =
        kExtentSigmas * std::sqrt(k.fx * k.fx * (1.f + lx * lx) + k.fy * k.fy * (1.f + ly * ly));
    width_ = static_cast<float>(tiles_x * kTileSize);
    height_ = static_cast<float>(tiles_y * kTileSize);
  }

  bool misses(const float p[3], float max_sigma) const {
    const float* v = view_.m;
    const float tz = v[8] * p[0] + v[9] * p[1] + v[10] * p[2] + v[11];
    const float tx = v[0] * p[0] + v[1] * p[1] + v[2] * p[2] + v[3];
    const float ty = v[4] * p[0] + v[5] * p[1] + v[6] * p[2] + v[7];
    // (radius + 1 for its ceil) · z, and the centre · z, in pixels.
    const float reach = reach_per_sigma_ * max_sigma + (kExtentSigmas * 0.79f + 1.1f) * tz;
    const float u = k_.fx * tx + k_.cx * tz, w = k_.fy * ty + k_.cy * tz;
    // Bitwise ors: no branches to mispredict on Gaussians in random order around the camera. Each
    // test is written so that a NaN (broken input) also counts as a miss.
    return !(tz > kNearZ) | !(u + reach >= 0.f) | !(u - reach < width_ * tz) | !(w + reach >= 0.f) |
           !(w - reach < height_ * tz);
  }

 private:
  ViewMatrix view_;
  Intrinsics k_;
  float reach_per_sigma_ = 0.f;
  float width_ = 0.f, height_ = 0.f;
};

/// Colour seen along unit direction `dir` (from the camera to the Gaussian) from SH coefficients
/// `sh` ([coeffs][3], channel fastest) of degree 0–3: 0.5 + SH(dir), clamped at 0.
[[gnu::always_inline]] inline Eigen::Vector3f sh_color(int degree, const float* sh,
                                                       const Eigen::Vector3f& dir) {
  constexpr float c0 = 0.28209479177387814f;
  constexpr float c1 = 0.4886025119029199f;
  constexpr float c2[5] = {1.0925484305920792f, -1.0925484305920792f, 0.31539156525252005f,
                           -1.0925484305920792f, 0.5462742152960396f};
  constexpr float c3[7] = {-0.5900435899266435f, 2.890611442640554f,   -0.4570457994644658f,
                           0.3731763325901154f,  -0.4570457994644658f, 1.445305721320277f,
                           -0.5900435899266435f};
  float basis[16];
  basis[0] = c0;
  int n = 1;
  if (degree > 0) {
    const float x = dir.x(), y = dir.y(), z = dir.z();
    basis[1] = -c1 * y;
    basis[2] = c1 * z;
    basis[3] = -c1 * x;
    n = 4;
    if (degree > 1) {
      const float xx = x * x, yy = y * y, zz = z * z, xy = x * y, yz = y * z, xz = x * z;
      basis[4] = c2[0] * xy;
      basis[5] = c2[1] * yz;
      basis[6] = c2[2] * (2.f * zz - xx - yy);
      basis[7] = c2[3] * xz;
      basis[8] = c2[4] * (xx - yy);
      n = 9;
      if (degree > 2) {
        basis[9] = c3[0] * y * (3.f * xx - yy);
        basis[10] = c3[1] * xy * z;
        basis[11] = c3[2] * y * (4.f * zz - xx - yy);
        basis[12] = c3[3] * z * (2.f * zz - 3.f * xx - 3.f * yy);
        basis[13] = c3[4] * x * (4.f * zz - xx - yy);
        basis[14] = c3[5] * z * (xx - yy);
        basis[15] = c3[6] * x * (xx - 3.f * yy);
        n = 16;
      }
    }
  }
  Eigen::Vector3f color = Eigen::Vector3f::Zero();
  for (int i = 0; i < n; ++i) {
    color += basis[i] * Eigen::Vector3f(sh[i * 3], sh[i * 3 + 1], sh[i * 3 + 2]);
  }
  return (color + Eigen::Vector3f::Constant(0.5f)).cwiseMax(0.f);
}

/// α of a splat with conic `conic` and opacity `opacity` at offset (dx, dy) = centre − pixel,
/// before the 1/255 skip: min(0.99, o · exp(power)), or 0 where power > 0.
inline float splat_alpha(const float conic[3], float opacity, float dx, float dy) {
  const float power = -0.5f * (conic[0] * dx * dx + conic[2] * dy * dy) - conic[1] * dx * dy;
  if (power > 0.f) return 0.f;
  return std::min(kMaxAlpha, opacity * std::exp(power));
}

}  // namespace skytopia::render
