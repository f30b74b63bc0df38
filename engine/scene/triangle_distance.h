// Exact distance from a point to a triangle: the brute-force reference for the SDF, and the exact
// near-surface values inside the SDF builder.
//
//   Eigen::Vector3f c = scene::closest_point_on_triangle(p, a, b, c);
//   float d = scene::point_triangle_distance(p, a, b, c);
#pragma once

#include <Eigen/Core>

namespace skytopia::scene {

/// The point of triangle (a, b, c) nearest to p, found by Voronoi regions of the vertices, edges
/// and face (Ericson, Real-Time Collision Detection, 5.1.5). Works for degenerate triangles too.
inline Eigen::Vector3f closest_point_on_triangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                                 const Eigen::Vector3f& b,
                                                 const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.f && d2 <= 0.f) return a;
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.f && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.f && d1 >= 0.f && d3 <= 0.f) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.f && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.f && d2 >= 0.f && d6 <= 0.f) return a + ac * (d2 / (d2 - d6));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0.f && (d4 - d3) >= 0.f && (d5 - d6) >= 0.f)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const float denom = va + vb + vc;
  if (!(denom > 0.f)) return a;  // degenerate: every edge test above failed only through rounding
  return a + ab * (vb / denom) + ac * (vc / denom);
}

inline float point_triangle_distance(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                     const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  return (p - closest_point_on_triangle(p, a, b, c)).norm();
}

}  // namespace skytopia::scene
