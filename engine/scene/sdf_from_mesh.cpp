// sdf_from_mesh: narrow band of exact distances, exact distance transform beyond it, winding-number
// sign.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "engine/core/memory.h"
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
  std::vector<float> dist;
  core::reserve_huge_pages(&dist, g.count());
  dist.assign(g.count(), std::numeric_limits<float>::infinity());
  // Threads own slabs of y: scenes are wide and flat, so slabs of z would leave the ground and
  // everything on it to one thread.
  parallel_slabs(g.dims.y(), threads, [&](int j0, int j1) {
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
      lo[1] = std::max(lo[1], j0);
      hi[1] = std::min(hi[1], j1 - 1);
      if (lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]) continue;
      int w = 0;  // the walk axis: the normal's dominant component
      for (int ax = 1; ax < 3; ++ax)
        if (std::abs(n[ax]) > std::abs(n[w])) w = ax;
      const int u = (w + 1) % 3, v = (w + 2) % 3;
      const float reach = band / std::abs(n[w]);
      // Barycentric set-up: where a node projects inside the triangle its distance is just the
      // plane distance, which saves the full closest-point search for most nodes of large faces.
      const Eigen::Vector3f e0 = b - a, e1 = c - a;
      const float d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1);
      const float inv_den = 1.f / (d00 * d11 - d01 * d01);
      // The triangle's outline in the (u, v) plane, as three edge lines with unit outward normals.
      // Projection along w never lengthens a distance, so a column further than `band` outside
      // any edge line holds no node of the band.
      const Eigen::Vector2f t2[3] = {{a[u], a[v]}, {b[u], b[v]}, {c[u], c[v]}};
      const float winding = n[w] > 0.f ? 1.f : -1.f;  // (u, v, w) is right-handed
      Eigen::Vector2f edge_n[3];
      float edge_o[3];
      for (int e = 0; e < 3; ++e) {
        const Eigen::Vector2f d = t2[(e + 1) % 3] - t2[e];
        const Eigen::Vector2f out = winding * Eigen::Vector2f(d.y(), -d.x());
        const float len = out.norm();
        edge_n[e] = len > 0.f ? Eigen::Vector2f(out / len) : Eigen::Vector2f::Zero();
        edge_o[e] = edge_n[e].dot(t2[e]);
      }
      int idx[3];
      for (idx[v] = lo[v]; idx[v] <= hi[v]; ++idx[v])
        for (idx[u] = lo[u]; idx[u] <= hi[u]; ++idx[u]) {
          const float pu = g.origin[u] + g.h * static_cast<float>(idx[u]);
          const float pv = g.origin[v] + g.h * static_cast<float>(idx[v]);
          const Eigen::Vector2f p2(pu, pv);
          if (edge_n[0].dot(p2) - edge_o[0] > band || edge_n[1].dot(p2) - edge_o[1] > band ||
              edge_n[2].dot(p2) - edge_o[2] > band)
            continue;
          const float pw = a[w] - (n[u] * (pu - a[u]) + n[v] * (pv - a[v])) / n[w];
          const int w0 =
              std::max(lo[w], static_cast<int>(std::ceil((pw - reach - g.origin[w]) / g.h)));
          const int w1 =
              std::min(hi[w], static_cast<int>(std::floor((pw + reach - g.origin[w]) / g.h)));
          for (idx[w] = w0; idx[w] <= w1; ++idx[w]) {
            const Eigen::Vector3f q = g.node(idx[0], idx[1], idx[2]) - a;
            const float d20 = q.dot(e0), d21 = q.dot(e1);
            const float bv = (d11 * d20 - d01 * d21) * inv_den;
            const float bw = (d00 * d21 - d01 * d20) * inv_den;
            const float d = bv >= 0.f && bw >= 0.f && bv + bw <= 1.f
                                ? std::abs(n.dot(q))
                                : point_triangle_distance(q + a, a, b, c);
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
std::vector<uint8_t> winding_inside(const CollisionMesh& mesh, const Grid& g, int threads) {
  const int nx = g.dims.x(), nz = g.dims.z();
  std::vector<uint8_t> inside;
  core::reserve_huge_pages(&inside, g.count());
  inside.assign(g.count(), 0);
  // Each thread owns the columns of a slab of y: it collects their crossings, then sweeps them.
  parallel_slabs(g.dims.y(), threads, [&](int slab0, int slab1) {
    std::vector<Crossing> crossings;
    for (const auto& t : mesh.triangles) {
      const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
      Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
      Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
      const double ox = g.origin.x(), oy = g.origin.y(), h = g.h;
      const int j0 =
          std::max(slab0, static_cast<int>(std::ceil((std::min({a.y(), b.y(), c.y()}) - oy) / h)));
      const int j1 = std::min(
          slab1 - 1, static_cast<int>(std::floor((std::max({a.y(), b.y(), c.y()}) - oy) / h)));
      if (j0 > j1) continue;
      const Eigen::Vector3d n = (b - a).cross(c - a);
      if (n.z() == 0.0) continue;  // vertical or degenerate: a vertical ray does not cross it
      const int8_t sign = n.z() > 0.0 ? 1 : -1;
      if (orient(a.x(), a.y(), b.x(), b.y(), c.x(), c.y()) < 0.0) std::swap(b, c);
      const int i0 =
          std::max(0, static_cast<int>(std::ceil((std::min({a.x(), b.x(), c.x()}) - ox) / h)));
      const int i1 = std::min(
          nx - 1, static_cast<int>(std::floor((std::max({a.x(), b.x(), c.x()}) - ox) / h)));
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
  });
  return inside;
}

}  // namespace

Sdf sdf_from_mesh(const CollisionMesh& mesh, const Aabb& region, const SdfOptions& options) {
  const Grid g = detail::make_sdf_grid(region, options, "collision mesh");
  // Every point in space lies within half a voxel diagonal of a node, so a band of that radius
  // gives every surface point an exactly known node nearby.
  const float band = 0.5f * std::sqrt(3.f) * g.h * 1.001f;
  // One grid holds the band distances, then the transform's costs, then the signed field: at
  // tens of megabytes per grid, allocating and first-touching more of them costs more than the
  // arithmetic.
  std::vector<float> field = narrow_band(mesh, g, band, options.threads);
  const std::vector<uint8_t> inside = winding_inside(mesh, g, options.threads);

  // Beyond the band: squared distance to the nearest band node plus that node's own squared
  // distance, in voxel units (a generalised distance transform with the band as initial costs).
  // A band node keeps its own cost, since any other node is at least one voxel away and band
  // costs are below 0.75 voxel^2.
  const float inv_h2 = 1.f / (g.h * g.h);
  for (float& v : field) v = std::isfinite(v) ? v * v * inv_h2 : kEdtFar;
  squared_distance_transform(&field, g.dims, options.threads);
  for (size_t n = 0; n < field.size(); ++n) {
    const float d = std::sqrt(field[n]) * g.h;
    field[n] = inside[n] ? -d : d;
  }
  return Sdf(g.origin, g.h, g.dims, std::move(field));
}

}  // namespace skytopia::scene
