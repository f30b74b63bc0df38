// Brute-force geometry shared by the procedural tests: closedness, volume, point-in-solid and
// point-to-triangle distance. Slow and obvious on purpose: these are the references.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/scene/collision_mesh.h"
#include "engine/scene/procedural/mesh_builder.h"

namespace skytopia::scene::procedural::testing {

/// Every directed edge of triangles [first, first + count) appears exactly once, and so does its
/// reverse: the surface is closed and consistently wound.
inline ::testing::AssertionResult is_closed(const CollisionMesh& m, size_t first = 0,
                                            size_t count = SIZE_MAX) {
  count = std::min(count, m.triangles.size() - first);
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  for (size_t t = first; t < first + count; ++t) {
    const auto& tri = m.triangles[t];
    for (int k = 0; k < 3; ++k) edges.emplace_back(tri[k], tri[(k + 1) % 3]);
  }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i + 1 < edges.size(); ++i) {
    if (edges[i] == edges[i + 1])
      return ::testing::AssertionFailure() << "edge " << edges[i].first << "->" << edges[i].second
                                           << " is used twice in the same direction";
  }
  for (const auto& e : edges) {
    if (!std::binary_search(edges.begin(), edges.end(), std::make_pair(e.second, e.first)))
      return ::testing::AssertionFailure()
             << "edge " << e.first << "->" << e.second << " has no opposite edge";
  }
  return ::testing::AssertionSuccess();
}

/// Signed volume enclosed by triangles [first, first + count); positive when wound outward.
inline double signed_volume(const CollisionMesh& m, size_t first = 0, size_t count = SIZE_MAX) {
  count = std::min(count, m.triangles.size() - first);
  double v = 0.0;
  for (size_t t = first; t < first + count; ++t) {
    const auto& tri = m.triangles[t];
    const Eigen::Vector3d a = m.vertices[tri[0]].cast<double>();
    const Eigen::Vector3d b = m.vertices[tri[1]].cast<double>();
    const Eigen::Vector3d c = m.vertices[tri[2]].cast<double>();
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

/// Whether the ray p + t d (t > 0) crosses triangle abc (Moller-Trumbore).
inline bool ray_hits(const Eigen::Vector3d& p, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                     const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a, h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-14) return false;
  const Eigen::Vector3d s = p - a;
  const double u = s.dot(h) / det;
  if (u < 0.0 || u > 1.0) return false;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) / det;
  if (v < 0.0 || u + v > 1.0) return false;
  return e2.dot(q) / det > 1e-9;
}

/// The solids of a mesh (label_solids) with their triangles and boxes, for point queries.
struct SolidIndex {
  explicit SolidIndex(const CollisionMesh& mesh) : m(mesh) {
    uint32_t n = 0;
    const std::vector<uint32_t> label = label_solids(mesh, &n);
    triangles.resize(n);
    boxes.assign(n, Aabb::empty());
    for (uint32_t t = 0; t < mesh.triangles.size(); ++t) {
      const uint32_t s = label[mesh.triangles[t][0]];
      triangles[s].push_back(t);
      for (uint32_t v : mesh.triangles[t]) boxes[s].extend(mesh.vertices[v]);
    }
  }

  /// Whether `p` is inside some solid: ray parity, solid by solid, so overlapping solids (a union)
  /// do not cancel each other out.
  bool inside_any(const Eigen::Vector3f& p) const {
    // An irrational-looking direction, so the ray does not graze the edges of axis-aligned boxes.
    const Eigen::Vector3d d = Eigen::Vector3d(0.5377, 0.3123, 0.7832).normalized();
    const Eigen::Vector3d pd = p.cast<double>();
    for (size_t s = 0; s < triangles.size(); ++s) {
      if (!boxes[s].contains(p)) continue;
      int crossings = 0;
      for (uint32_t t : triangles[s]) {
        const auto& tri = m.triangles[t];
        crossings += ray_hits(pd, d, m.vertices[tri[0]].cast<double>(),
                              m.vertices[tri[1]].cast<double>(), m.vertices[tri[2]].cast<double>());
      }
      if (crossings % 2 == 1) return true;
    }
    return false;
  }

  const CollisionMesh& m;
  std::vector<std::vector<uint32_t>> triangles;  ///< [solid] triangle indices
  std::vector<Aabb> boxes;                       ///< [solid]
};

inline bool inside_any_solid(const CollisionMesh& m, const Eigen::Vector3f& p) {
  return SolidIndex(m).inside_any(p);
}

/// Distance from p to triangle abc (closest point by regions, as in Ericson's book).
inline float point_triangle_distance(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                     const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.f && d2 <= 0.f) return (p - a).norm();
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.f && d4 <= d3) return (p - b).norm();
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.f && d1 >= 0.f && d3 <= 0.f) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.f && d5 <= d6) return (p - c).norm();
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.f && d2 >= 0.f && d6 <= 0.f) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0.f && (d4 - d3) >= 0.f && (d5 - d6) >= 0.f)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const float denom = 1.f / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

}  // namespace skytopia::scene::procedural::testing
