// sdf_from_mesh: narrow band of exact distances, exact distance transform beyond it, winding-number
// sign.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "engine/scene/distance_transform.h"
#include "engine/scene/sdf_builder.h"
#include "engine/scene/sdf_grid.h"
#include "engine/scene/triangle_distance.h"

namespace skytopia::scene {

namespace {

using detail::parallel_slabs;
using Grid = detail::SdfGrid;

// Exact unsigned distance at every node within `band` of a triangle; +inf elsewhere. For each
// triangle the nodes are walked along its dominant normal axis only where the plane is within
// `band`, so a triangle costs a few nodes per grid column instead of its whole bounding box.
std::vector<float> narrow_band(const CollisionMesh& mesh, const Grid& g, float band, int threads) {
  std::vector<float> dist(g.count(), std::numeric_limits<float>::infinity());
  parallel_slabs(g.dims.z(), threads, [&](int k0, int k1) {
    for (const auto& t : mesh.triangles) {
      const Eigen::Vector3f &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]],
                            &c = mesh.vertices[t[2]];
      Eigen::Vector3f n = (b - a).cross(c - a);
      const float n_len = n.norm();
      if (!(n_len > 0.f)) continue;
      n /= n_len;
      int lo[3], hi[3];
      for (int ax = 0; ax < 3; ++ax) {
        const float mn = std::min({a[ax], b[ax], c[ax]}) - band - g.origin[ax];
        const float mx = std::max({a[ax], b[ax], c[ax]}) + band - g.origin[ax];
        lo[ax] = std::max(0, static_cast<int>(std::ceil(mn / g.h)));
        hi[ax] = std::min(g.dims[ax] - 1, static_cast<int>(std::floor(mx / g.h)));
      }
      lo[2] = std::max(lo[2], k0);
      hi[2] = std::min(hi[2], k1 - 1);
      if (lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]) continue;
      int w = 0;  // the walk axis: the normal's dominant component
      for (int ax = 1; ax < 3; ++ax)
        if (std::abs(n[ax]) > std::abs(n[w])) w = ax;
      const int u = (w + 1) % 3, v = (w + 2) % 3;
      const float reach = band / std::abs(n[w]);
      int idx[3];
      for (idx[v] = lo[v]; idx[v] <= hi[v]; ++idx[v])
        for (idx[u] = lo[u]; idx[u] <= hi[u]; ++idx[u]) {
          const float pu = g.origin[u] + g.h * static_cast<float>(idx[u]);
          const float pv = g.origin[v] + g.h * static_cast<float>(idx[v]);
          const float pw = a[w] - (n[u] * (pu - a[u]) + n[v] * (pv - a[v])) / n[w];
          const int w0 =
              std::max(lo[w], static_cast<int>(std::ceil((pw - reach - g.origin[w]) / g.h)));
          const int w1 =
              std::min(hi[w], static_cast<int>(std::floor((pw + reach - g.origin[w]) / g.h)));
          for (idx[w] = w0; idx[w] <= w1; ++idx[w]) {
            const Eigen::Vector3f p = g.node(idx[0], idx[1], idx[2]);
            const float d = point_triangle_distance(p, a, b, c);
            float& slot = dist[g.index(idx[0], idx[1], idx[2])];
            if (d <= band && d < slot) slot = d;
          }
        }
    }
  });
  return dist;
}

struct Crossing {
  uint32_t column;
  float z;
  int8_t sign;  // +1 entering solid when moving down (an up-facing surface), -1 leaving it
};

double orient(double ax, double ay, double bx, double by, double cx, double cy) {
  return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
}

// Whether column point (x, y) is covered by the CCW 2D edge p->q, with the top-left rule for points
// exactly on the edge, so that a point on an edge shared by two triangles is counted once. The edge
// function is evaluated with the endpoints in a canonical order so that both triangles compute the
// same number.
bool edge_covers(double px, double py, double qx, double qy, double x, double y) {
  const bool canonical = px < qx || (px == qx && py < qy);
  const double e = canonical ? orient(px, py, qx, qy, x, y) : -orient(qx, qy, px, py, x, y);
  if (e != 0.0) return e > 0.0;
  const double dx = qx - px, dy = qy - py;
  return dy < 0.0 || (dy == 0.0 && dx < 0.0);
}

// Inside (true) where the winding number along the vertical ray from the top of the grid is
// positive.
std::vector<uint8_t> winding_inside(const CollisionMesh& mesh, const Grid& g) {
  const int nx = g.dims.x(), ny = g.dims.y(), nz = g.dims.z();
  std::vector<Crossing> crossings;
  crossings.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.z() == 0.0) continue;  // vertical or degenerate: a vertical ray does not cross it
    const int8_t sign = n.z() > 0.0 ? 1 : -1;
    if (orient(a.x(), a.y(), b.x(), b.y(), c.x(), c.y()) < 0.0) std::swap(b, c);
    const double ox = g.origin.x(), oy = g.origin.y(), h = g.h;
    const int i0 =
        std::max(0, static_cast<int>(std::ceil((std::min({a.x(), b.x(), c.x()}) - ox) / h)));
    const int i1 =
        std::min(nx - 1, static_cast<int>(std::floor((std::max({a.x(), b.x(), c.x()}) - ox) / h)));
    const int j0 =
        std::max(0, static_cast<int>(std::ceil((std::min({a.y(), b.y(), c.y()}) - oy) / h)));
    const int j1 =
        std::min(ny - 1, static_cast<int>(std::floor((std::max({a.y(), b.y(), c.y()}) - oy) / h)));
    for (int j = j0; j <= j1; ++j) {
      const double y = oy + h * j;
      for (int i = i0; i <= i1; ++i) {
        const double x = ox + h * i;
        if (!edge_covers(a.x(), a.y(), b.x(), b.y(), x, y) ||
            !edge_covers(b.x(), b.y(), c.x(), c.y(), x, y) ||
            !edge_covers(c.x(), c.y(), a.x(), a.y(), x, y))
          continue;
        const double z = a.z() - (n.x() * (x - a.x()) + n.y() * (y - a.y())) / n.z();
        crossings.push_back({static_cast<uint32_t>(i + nx * j), static_cast<float>(z), sign});
      }
    }
  }
  // Group by column (top first within a column), then sweep each column downward.
  std::sort(crossings.begin(), crossings.end(), [](const Crossing& l, const Crossing& r) {
    return l.column != r.column ? l.column < r.column : l.z > r.z;
  });
  std::vector<uint8_t> inside(g.count(), 0);
  for (size_t s = 0; s < crossings.size();) {
    size_t e = s;
    while (e < crossings.size() && crossings[e].column == crossings[s].column) ++e;
    const uint32_t col = crossings[s].column;
    const int i = static_cast<int>(col % static_cast<uint32_t>(nx));
    const int j = static_cast<int>(col / static_cast<uint32_t>(nx));
    int winding = 0;
    size_t next = s;
    for (int k = nz - 1; k >= 0; --k) {
      const float z = g.origin.z() + g.h * static_cast<float>(k);
      while (next < e && crossings[next].z > z) winding += crossings[next++].sign;
      if (winding > 0) inside[g.index(i, j, k)] = 1;
    }
    s = e;
  }
  return inside;
}

}  // namespace

Sdf sdf_from_mesh(const CollisionMesh& mesh, const Aabb& region, const SdfOptions& options) {
  const Grid g = detail::make_sdf_grid(region, options, "collision mesh");
  // Every point in space lies within half a voxel diagonal of a node, so a band of that radius
  // gives every surface point an exactly known node nearby.
  const float band = 0.5f * std::sqrt(3.f) * g.h * 1.001f;
  std::vector<float> exact = narrow_band(mesh, g, band, options.threads);
  const std::vector<uint8_t> inside = winding_inside(mesh, g);

  // Beyond the band: squared distance to the nearest band node plus that node's own distance, in
  // voxel units (a generalised distance transform with the band distances as initial costs).
  std::vector<float> f(g.count());
  const float inv_h2 = 1.f / (g.h * g.h);
  for (size_t n = 0; n < f.size(); ++n)
    f[n] = std::isfinite(exact[n]) ? exact[n] * exact[n] * inv_h2 : kEdtFar;
  squared_distance_transform(&f, g.dims, options.threads);

  std::vector<float> values(g.count());
  for (size_t n = 0; n < values.size(); ++n) {
    const float d = std::isfinite(exact[n]) ? exact[n] : std::sqrt(f[n]) * g.h;
    values[n] = inside[n] ? -d : d;
  }
  return Sdf(g.origin, g.h, g.dims, std::move(values));
}

}  // namespace skytopia::scene
