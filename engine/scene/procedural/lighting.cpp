#include "engine/scene/procedural/lighting.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "engine/core/rng.h"

namespace skytopia::scene::procedural {
namespace {

using Eigen::Vector2f;
using Eigen::Vector3f;

constexpr uint64_t kLightSalt = 0x119A7;
constexpr float kNone = -std::numeric_limits<float>::infinity();

// Raises the cell under `p` to `z`.
void raise(HeightField* f, const Vector2f& p, float z) {
  const int i = static_cast<int>(std::lround((p.x() - f->origin.x()) / f->cell));
  const int j = static_cast<int>(std::lround((p.y() - f->origin.y()) / f->cell));
  if (i < 0 || j < 0 || i >= f->nx || j >= f->ny) return;
  float& h = f->height[static_cast<size_t>(j) * f->nx + i];
  h = std::max(h, z);
}

// Points of triangle abc at most half a cell apart, edges included.
template <typename F>
void cover(const Vector3f& a, const Vector3f& b, const Vector3f& c, float cell, F&& visit) {
  const float span =
      std::max({(b - a).head<2>().norm(), (c - a).head<2>().norm(), (c - b).head<2>().norm()});
  const int n = std::max(1, static_cast<int>(std::ceil(2.f * span / cell)));
  for (int u = 0; u <= n; ++u)
    for (int v = 0; u + v <= n; ++v) {
      const float s = static_cast<float>(u) / n, t = static_cast<float>(v) / n;
      visit(a + s * (b - a) + t * (c - a));
    }
}

// The rotation's local z axis: the normal of a flat Gaussian.
Vector3f normal_of(const Eigen::Vector4f& wxyz) {
  const Eigen::Quaternionf q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  return q.normalized() * Vector3f::UnitZ();
}

}  // namespace

Lighting scene_lighting(Family family, uint64_t seed) {
  Lighting l;
  if (family == Family::kIndoor) {
    l.outdoor = false;
    l.to_light = Vector3f::UnitZ();
    l.ambient = 0.55f;
    l.wrap = 1.f;
    l.direct_colour = {1.f, 0.97f, 0.9f};
    l.ambient_colour = {0.96f, 0.96f, 0.96f};
    l.exposure = 1.05f;
    return l;
  }
  core::Rng rng = core::Rng(seed).fork(kLightSalt);
  const float azimuth = rng.uniform(0.f, 2.f * std::numbers::pi_v<float>);
  const float elevation = rng.uniform(0.52f, 1.05f);  // 30..60 degrees
  l.to_light = {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                std::sin(elevation)};
  return l;
}

float HeightField::at(const Vector2f& p) const {
  const int i = static_cast<int>(std::lround((p.x() - origin.x()) / cell));
  const int j = static_cast<int>(std::lround((p.y() - origin.y()) / cell));
  if (i < 0 || j < 0 || i >= nx || j >= ny) return kNone;
  return height[static_cast<size_t>(j) * nx + i];
}

HeightField height_field(const CollisionMesh& mesh, const Aabb& area, float cap, float cell) {
  HeightField f;
  f.cell = cell;
  f.origin = area.min.head<2>();
  const Vector2f size = (area.max - area.min).head<2>().cwiseMax(0.f);
  f.nx = static_cast<int>(std::ceil(size.x() / cell)) + 1;
  f.ny = static_cast<int>(std::ceil(size.y() / cell)) + 1;
  f.height.assign(static_cast<size_t>(f.nx) * f.ny, kNone);
  f.top = kNone;
  for (const auto& t : mesh.triangles) {
    const Vector3f& a = mesh.vertices[t[0]];
    const Vector3f& b = mesh.vertices[t[1]];
    const Vector3f& c = mesh.vertices[t[2]];
    if (std::min({a.z(), b.z(), c.z()}) > cap) continue;
    cover(a, b, c, cell, [&](const Vector3f& p) {
      const float z = std::min(p.z(), cap);
      raise(&f, p.head<2>(), z);
      f.top = std::max(f.top, z);
    });
  }
  return f;
}

float light_visibility(const HeightField& tops, const Vector3f& p, const Vector3f& n,
                       const Vector3f& to_light) {
  // Start a cell and a half off the surface, so a wall does not shade itself through the cells
  // its own top occupies; contact shadows are ambient occlusion's job.
  if (to_light.z() <= 0.f) return 1.f;
  const Vector3f start = p + 1.5f * tops.cell * n;
  float visible = 1.f;
  // The light rises (to_light.z > 0), so the walk ends once it is above everything.
  for (float t = 0.f;; t += tops.cell) {
    const Vector3f q = start + t * to_light;
    if (q.z() > tops.top) break;
    const float h = tops.at(q.head<2>());
    // Penumbra: an occluder just above the ray at distance t shades by how far it rises.
    const float width = 0.03f + 0.05f * t;
    visible = std::min(visible, std::clamp(0.5f + (q.z() - h) / width, 0.f, 1.f));
    if (visible == 0.f) break;
  }
  return visible;
}

float ambient_occlusion(const Sdf& sdf, const Vector3f& p, const Vector3f& n) {
  if (sdf.empty()) return 1.f;
  const float top = sdf.origin().z() + sdf.voxel() * static_cast<float>(sdf.dims().z() - 1);
  if (p.z() > top) return 1.f;
  float occlusion = 0.f, weight = 0.5f;
  for (int k = 1; k <= 4; ++k, weight *= 0.5f) {
    const float d = 0.1f * static_cast<float>(k);
    occlusion += weight * std::max(0.f, d - sdf.value(p + d * n));
  }
  // 2.5: a point on the floor against a wall gets about 0.6, one 20 cm from it about 0.94.
  return std::clamp(1.f - 2.5f * occlusion, 0.35f, 1.f);
}

void bake_lighting(GaussianCloud* cloud, const Lighting& l, const HeightField& tops,
                   const Sdf* sdf) {
  for (size_t i = 0; i < cloud->size(); ++i) {
    const Vector3f& p = cloud->positions[i];
    const Vector3f n = normal_of(cloud->rotations[i]);
    const float facing = (n.dot(l.to_light) + l.wrap) / (1.f + l.wrap);
    const float direct = facing > 0.f ? facing * light_visibility(tops, p, n, l.to_light) : 0.f;
    const float ao = sdf ? ambient_occlusion(*sdf, p, n) : 1.f;
    const Vector3f light = l.exposure * (l.ambient * ao * l.ambient_colour +
                                         (1.f - l.ambient) * direct * l.direct_colour);
    float* dc = cloud->sh_of(i);
    for (int ch = 0; ch < 3; ++ch) {
      const float rgb = std::clamp((0.5f + kShC0 * dc[ch]) * light[ch], 0.f, 1.f);
      dc[ch] = rgb_to_sh_dc(rgb);
    }
  }
}

}  // namespace skytopia::scene::procedural
