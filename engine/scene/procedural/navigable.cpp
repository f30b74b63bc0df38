#include "engine/scene/procedural/navigable.h"

#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "engine/scene/procedural/mesh_builder.h"

namespace skytopia::scene::procedural {
namespace {

using Eigen::Vector2f;

float cross(const Vector2f& o, const Vector2f& a, const Vector2f& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain; counter-clockwise, no repeated or collinear points.
std::vector<Vector2f> convex_hull(std::vector<Vector2f> pts) {
  std::sort(pts.begin(), pts.end(), [](const Vector2f& a, const Vector2f& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Vector2f> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.f) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.f) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

float segment_distance(const Vector2f& p, const Vector2f& a, const Vector2f& b) {
  const Vector2f ab = b - a;
  const float len2 = ab.squaredNorm();
  const float t = len2 > 0.f ? std::clamp((p - a).dot(ab) / len2, 0.f, 1.f) : 0.f;
  return (p - (a + t * ab)).norm();
}

// Whether p lies inside the convex polygon or within `r` of it.
bool near_polygon(const std::vector<Vector2f>& poly, const Vector2f& p, float r) {
  const size_t n = poly.size();
  if (n == 1) return (p - poly[0]).norm() <= r;
  bool inside = n >= 3;
  for (size_t i = 0; i < n && inside; ++i) inside = cross(poly[i], poly[(i + 1) % n], p) >= 0.f;
  if (inside) return true;
  for (size_t i = 0; i < n; ++i) {
    if (segment_distance(p, poly[i], poly[(i + 1) % n]) <= r) return true;
  }
  return false;
}

}  // namespace

size_t NavigableRaster::free_cells() const {
  return static_cast<size_t>(std::count(free.begin(), free.end(), uint8_t{1}));
}

bool NavigableRaster::free_at(const Vector2f& p) const {
  const Vector2f q = (p - origin) / cell;
  const int i = static_cast<int>(std::floor(q.x())), j = static_cast<int>(std::floor(q.y()));
  if (i < 0 || j < 0 || i >= nx || j >= ny) return false;
  return free[static_cast<size_t>(j) * nx + i] != 0;
}

NavigableRaster navigable_raster(const CollisionMesh& mesh, const Aabb& bounds, float z_min,
                                 float z_max, float inflation, float cell) {
  SKY_DEMAND(cell > 0.f && inflation >= 0.f && z_min <= z_max && !bounds.is_empty());
  NavigableRaster r;
  r.origin = bounds.min.head<2>();
  r.cell = cell;
  const Vector2f size = bounds.size().head<2>();
  r.nx = static_cast<int>(std::ceil(size.x() / cell - 1e-4f));
  r.ny = static_cast<int>(std::ceil(size.y() / cell - 1e-4f));
  r.free.assign(static_cast<size_t>(r.nx) * r.ny, 0);
  for (int j = 0; j < r.ny; ++j) {
    for (int i = 0; i < r.nx; ++i) {
      const Vector2f c = r.centre(i, j);
      if (c.x() <= bounds.max.x() && c.y() <= bounds.max.y()) r.free[j * r.nx + i] = 1;
    }
  }

  uint32_t solids = 0;
  const std::vector<uint32_t> label = label_solids(mesh, &solids);
  std::vector<std::vector<Vector2f>> points(solids);
  std::vector<float> lo(solids, INFINITY), hi(solids, -INFINITY);
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (label[v] == kNoSolid) continue;
    const auto& p = mesh.vertices[v];
    points[label[v]].push_back(p.head<2>());
    lo[label[v]] = std::min(lo[label[v]], p.z());
    hi[label[v]] = std::max(hi[label[v]], p.z());
  }
  for (uint32_t s = 0; s < solids; ++s) {
    if (hi[s] < z_min || lo[s] > z_max) continue;
    const std::vector<Vector2f> hull = convex_hull(points[s]);
    Vector2f bmin = hull[0], bmax = hull[0];
    for (const auto& p : hull) {
      bmin = bmin.cwiseMin(p);
      bmax = bmax.cwiseMax(p);
    }
    const int i0 =
        std::max(0, static_cast<int>(std::floor((bmin.x() - inflation - r.origin.x()) / cell)));
    const int j0 =
        std::max(0, static_cast<int>(std::floor((bmin.y() - inflation - r.origin.y()) / cell)));
    const int i1 = std::min(
        r.nx - 1, static_cast<int>(std::floor((bmax.x() + inflation - r.origin.x()) / cell)));
    const int j1 = std::min(
        r.ny - 1, static_cast<int>(std::floor((bmax.y() + inflation - r.origin.y()) / cell)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        uint8_t& f = r.free[static_cast<size_t>(j) * r.nx + i];
        if (f && near_polygon(hull, r.centre(i, j), inflation)) f = 0;
      }
    }
  }
  return r;
}

}  // namespace skytopia::scene::procedural
