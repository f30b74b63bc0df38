#include "engine/scene/procedural/surface_sampler.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "engine/core/error.h"
#include "engine/core/rng.h"
#include "engine/scene/procedural/mesh_builder.h"

namespace skytopia::scene::procedural {
namespace {

using Eigen::Vector3f;

// Faces lying exactly on a face of the bounds (walls, floor, ceiling) must survive clipping despite
// rounding: points this close outside a plane count as on it.
constexpr float kClipSlack = 1e-4f;

// A convex polygon small enough to live on the stack: a triangle clipped by six planes has at most
// nine corners.
struct Polygon {
  std::array<Vector3f, 12> p;
  int n = 0;
};

// Sutherland-Hodgman against one half-space: keeps the points with s * (p[axis] - limit) <= slack.
// Edges are cut at the exact plane, so clipped areas are exact.
void clip(Polygon* poly, int axis, float limit, float s) {
  Polygon out;
  for (int i = 0; i < poly->n; ++i) {
    const Vector3f& p = poly->p[i];
    const Vector3f& q = poly->p[(i + 1) % poly->n];
    const float dp = s * (p[axis] - limit), dq = s * (q[axis] - limit);
    if (dp <= kClipSlack) out.p[out.n++] = p;
    // Only an edge that truly crosses gets a new corner; one whose end lies in the slack band
    // already has that end (nearly) on the plane.
    if ((dp < 0.f && dq > kClipSlack) || (dp > kClipSlack && dq < 0.f)) {
      const float t = dp / (dp - dq);
      Vector3f x = p + t * (q - p);
      x[axis] = limit;  // exact, so clipped points never stray outside by rounding
      out.p[out.n++] = x;
    }
  }
  *poly = out;
}

float triangle_area(const Vector3f& a, const Vector3f& b, const Vector3f& c) {
  return 0.5f * (b - a).cross(c - a).norm();
}

}  // namespace

std::vector<SurfacePatch> visible_patches(const CollisionMesh& mesh, const Aabb& bounds) {
  std::vector<SurfacePatch> out;
  const Vector3f lo = bounds.min - Vector3f::Constant(kClipSlack);
  const Vector3f hi = bounds.max + Vector3f::Constant(kClipSlack);
  const Vector3f& cut_lo = bounds.min;
  const Vector3f& cut_hi = bounds.max;
  for (uint32_t ti = 0; ti < mesh.triangles.size(); ++ti) {
    const auto& t = mesh.triangles[ti];
    const Vector3f& a = mesh.vertices[t[0]];
    const Vector3f& b = mesh.vertices[t[1]];
    const Vector3f& c = mesh.vertices[t[2]];
    const Vector3f tmin = a.cwiseMin(b).cwiseMin(c), tmax = a.cwiseMax(b).cwiseMax(c);
    if ((tmin.array() > hi.array()).any() || (tmax.array() < lo.array()).any()) continue;
    const Vector3f cross = (b - a).cross(c - a);
    const float len = cross.norm();
    if (len < 1e-10f) continue;
    const Vector3f n = cross / len;
    // The face is seen from the flight volume only if some corner of it lies in front of the plane.
    // The corner of the box furthest along n picks max or min per axis by the sign of n.
    const Vector3f corner = (n.array() > 0.f).select(bounds.max, bounds.min);
    if (n.dot(corner - a) <= 1e-4f) continue;
    if ((tmin.array() >= lo.array()).all() && (tmax.array() <= hi.array()).all()) {
      out.push_back({a, b, c, ti});  // the common case: wholly inside, nothing to clip
      continue;
    }
    Polygon poly;
    poly.p[0] = a, poly.p[1] = b, poly.p[2] = c, poly.n = 3;
    for (int axis = 0; axis < 3 && poly.n >= 3; ++axis) {
      if (tmax[axis] > hi[axis]) clip(&poly, axis, cut_hi[axis], 1.f);
      if (poly.n >= 3 && tmin[axis] < lo[axis]) clip(&poly, axis, cut_lo[axis], -1.f);
    }
    for (int k = 1; k + 1 < poly.n; ++k) {
      if (triangle_area(poly.p[0], poly.p[k], poly.p[k + 1]) < 1e-8f) continue;
      out.push_back({poly.p[0], poly.p[k], poly.p[k + 1], ti});
    }
  }
  return out;
}

double patch_area(std::span<const SurfacePatch> patches) {
  double sum = 0.0;
  for (const auto& p : patches) sum += triangle_area(p.a, p.b, p.c);
  return sum;
}

float tangential_sigma(double area, size_t count) {
  SKY_DEMAND(count > 0);
  return static_cast<float>(std::sqrt(area / static_cast<double>(count)));
}

GaussianCloud sample_surface(std::span<const SurfacePatch> patches, const CollisionMesh& mesh,
                             std::span<const uint16_t> triangle_material,
                             std::span<const Material> materials, size_t count, uint64_t seed,
                             std::vector<uint32_t>* source_triangle) {
  SKY_DEMAND(!patches.empty() && count > 0);
  SKY_DEMAND(triangle_material.size() == mesh.triangles.size());
  // Cumulative areas in double: with ~10^5 patches a float running sum would lose the small ones.
  std::vector<double> cumulative(patches.size());
  double total = 0.0;
  for (size_t i = 0; i < patches.size(); ++i) {
    total += triangle_area(patches[i].a, patches[i].b, patches[i].c);
    cumulative[i] = total;
  }
  SKY_DEMAND(total > 0.0);
  const float sigma = tangential_sigma(total, count);

  GaussianCloud cloud;
  cloud.sh_degree = 0;
  cloud.resize(count);
  if (source_triangle) source_triangle->resize(count);
  core::Rng rng(seed);
  for (size_t i = 0; i < count; ++i) {
    const double r = rng.uniform() * total;
    const size_t k = std::min<size_t>(
        std::upper_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin(),
        patches.size() - 1);
    const SurfacePatch& patch = patches[k];
    // Uniform on the triangle: the square root folds the unit square onto it without bias.
    const float s = std::sqrt(static_cast<float>(rng.uniform()));
    const float w = static_cast<float>(rng.uniform());
    const Vector3f p = (1.f - s) * patch.a + s * (1.f - w) * patch.b + s * w * patch.c;

    const auto& tri = mesh.triangles[patch.triangle];
    const Vector3f n = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]])
                           .cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]])
                           .normalized();
    Vector3f t1, t2;
    tangent_frame(n, &t1, &t2);
    const float spin = rng.uniform(0.f, 6.2831853f);
    const Vector3f e1 = std::cos(spin) * t1 + std::sin(spin) * t2;
    Eigen::Matrix3f rot;
    rot.col(0) = e1;
    rot.col(1) = n.cross(e1);
    rot.col(2) = n;
    Eigen::Quaternionf q(rot);
    q.normalize();
    if (q.w() < 0.f) q.coeffs() = -q.coeffs();  // one sign per rotation keeps outputs comparable

    const float aniso = rng.uniform(0.8f, 1.25f);
    const float opacity = rng.uniform(0.85f, 1.f);
    const uint16_t mi = triangle_material[patch.triangle];
    SKY_DEMAND(mi < materials.size());
    // The colour is the texture averaged over the Gaussian's footprint (four taps at +-0.5 sigma),
    // so that mortar lines and board gaps narrower than the sampling read as soft lines instead of
    // scattered dark Gaussians.
    const Vector3f a1 = 0.5f * sigma * aniso * e1, a2 = 0.5f * sigma / aniso * rot.col(1);
    const Material& mat = materials[mi];
    const Vector3f rgb = 0.25f * (shade(mat, p + a1 + a2, n) + shade(mat, p + a1 - a2, n) +
                                  shade(mat, p - a1 + a2, n) + shade(mat, p - a1 - a2, n));

    cloud.positions[i] = p;
    cloud.scales[i] = Vector3f(sigma * aniso, sigma / aniso, 0.1f * sigma);
    cloud.rotations[i] = Eigen::Vector4f(q.w(), q.x(), q.y(), q.z());
    cloud.opacities[i] = opacity;
    float* dc = cloud.sh_of(i);
    for (int ch = 0; ch < 3; ++ch) dc[ch] = rgb_to_sh_dc(rgb[ch]);
    if (source_triangle) (*source_triangle)[i] = patch.triangle;
  }
  return cloud;
}

}  // namespace skytopia::scene::procedural
