#include "engine/render/top_down_map.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "engine/render/splat.h"

namespace skytopia::render {

namespace {

constexpr float kOccupiedTint[3] = {0.85f, 0.1f, 0.1f};
constexpr float kTintStrength = 0.55f;

struct MapSplat {
  float u, v;      // centre, pixels
  float conic[3];  // inverse 2D covariance, pixels⁻²
  int radius;      // pixels
  float opacity;
  float z;  // world height
  Eigen::Vector3f color;
};

}  // namespace

TopDownMap render_top_down(const scene::Scene& scene, const MapOptions& options) {
  const scene::SceneSpec& spec = scene.spec;
  SKY_DEMAND(options.metres_per_pixel > 0.f);
  const scene::Aabb& b = spec.bounds;
  const Eigen::Vector3f extent = b.max - b.min;
  float mpp = options.metres_per_pixel;
  mpp = std::max(mpp, std::max(extent.x(), extent.y()) / static_cast<float>(options.max_size));

  TopDownMap map;
  map.metres_per_pixel = mpp;
  const int width = std::max(1, static_cast<int>(std::ceil(extent.x() / mpp)));
  const int height = std::max(1, static_cast<int>(std::ceil(extent.y() / mpp)));
  map.north_west = {b.min.x() + 0.5f * mpp, b.max.y() - 0.5f * mpp};
  const float cut = std::isnan(options.cut_height) ? spec.flight_z_max + 0.5f : options.cut_height;

  // Project every Gaussian below the cut straight down: its 2D covariance is the xy block of the
  // world covariance, and it is seen from above, so its colour is the one for a downward ray.
  const scene::GaussianCloud& cloud = scene.gaussians;
  const scene::Transform& tf = spec.transform;
  const Eigen::Matrix3f r = tf.rotation.normalized().toRotationMatrix();
  const Eigen::Vector3f down_in_cloud = r.transpose() * Eigen::Vector3f(0.f, 0.f, -1.f);
  std::vector<MapSplat> splats;
  splats.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f p = tf.apply(cloud.positions[i]);
    if (!(p.z() <= cut) || cloud.opacities[i] < kMinAlpha || !p.allFinite()) continue;
    float c6[6];
    covariance_3d(cloud.scales[i], cloud.rotations[i], c6);
    Eigen::Matrix3f local;
    local << c6[0], c6[1], c6[2], c6[1], c6[3], c6[4], c6[2], c6[4], c6[5];
    const Eigen::Matrix3f world = tf.scale * tf.scale * r * local * r.transpose();
    const float px2 = 1.f / (mpp * mpp);
    // Image v runs south, so the xy covariance's off-diagonal changes sign.
    const float a = world(0, 0) * px2 + kDilation, bxy = -world(0, 1) * px2,
                c = world(1, 1) * px2 + kDilation;
    const float det = a * c - bxy * bxy;
    if (!(det > 0.f) || !std::isfinite(det)) continue;
    MapSplat s;
    s.u = (p.x() - map.north_west.x()) / mpp;
    s.v = (map.north_west.y() - p.y()) / mpp;
    s.conic[0] = c / det;
    s.conic[1] = -bxy / det;
    s.conic[2] = a / det;
    const float mid = 0.5f * (a + c);
    s.radius = static_cast<int>(std::ceil(std::min(
        kExtentSigmas * std::sqrt(mid + std::sqrt(std::max(0.1f, mid * mid - det))), 1e7f)));
    if (s.u + s.radius < 0 || s.v + s.radius < 0 || s.u - s.radius >= width ||
        s.v - s.radius >= height) {
      continue;
    }
    s.opacity = cloud.opacities[i];
    s.z = p.z();
    s.color = sh_color(cloud.sh_degree, cloud.sh_of(i), down_in_cloud);
    splats.push_back(s);
  }
  std::stable_sort(splats.begin(), splats.end(),
                   [](const MapSplat& x, const MapSplat& y) { return x.z > y.z; });

  // Front-to-back (top-down) compositing, one splat at a time over its square.
  const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
  std::vector<float> trans(pixels, 1.f);
  std::vector<float> color(pixels * 3, 0.f);
  for (const MapSplat& s : splats) {
    const int u0 = std::max(0, static_cast<int>(std::floor(s.u)) - s.radius);
    const int u1 = std::min(width - 1, static_cast<int>(std::ceil(s.u)) + s.radius);
    const int v0 = std::max(0, static_cast<int>(std::floor(s.v)) - s.radius);
    const int v1 = std::min(height - 1, static_cast<int>(std::ceil(s.v)) + s.radius);
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        const size_t p = static_cast<size_t>(v) * width + u;
        const float t = trans[p];
        if (t < kMinTransmittance) continue;
        const float alpha = splat_alpha(s.conic, s.opacity, s.u - u, s.v - v);
        if (alpha < kMinAlpha) continue;
        for (int ch = 0; ch < 3; ++ch) color[p * 3 + ch] += s.color[ch] * alpha * t;
        trans[p] = t * (1.f - alpha);
      }
    }
  }

  map.image = Frame::sized(width, height, false, false);
  Frame& image = map.image;
  const bool tint = options.occupancy && !scene.sdf.empty();
  const int band_samples = 4;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const size_t p = static_cast<size_t>(v) * width + u;
      float rgb[3] = {color[p * 3], color[p * 3 + 1], color[p * 3 + 2]};
      if (tint) {
        const Eigen::Vector2f xy = map.world_xy(static_cast<float>(u), static_cast<float>(v));
        bool occupied = false;
        for (int s = 0; s < band_samples && !occupied; ++s) {
          const float z = spec.flight_z_min + (spec.flight_z_max - spec.flight_z_min) *
                                                  static_cast<float>(s) / (band_samples - 1);
          occupied = scene.sdf.value({xy.x(), xy.y(), z}) <= 0.f;
        }
        if (occupied) {
          for (int ch = 0; ch < 3; ++ch) {
            rgb[ch] = (1.f - kTintStrength) * rgb[ch] + kTintStrength * kOccupiedTint[ch];
          }
        }
      }
      for (int ch = 0; ch < 3; ++ch) {
        image.rgb[p * 3 + ch] = to_byte(rgb[ch]);
      }
    }
  }
  return map;
}

}  // namespace skytopia::render
