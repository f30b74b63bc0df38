// A triangle mesh used for collision: the SDF is built from it.
//
//   scene::CollisionMesh mesh = scene::read_mesh("collision.ply");
//   mesh.validate("collision.ply");   // throws core::InputError on bad indices
//   scene::Aabb box = mesh.bounds();
//
// Triangles are wound counter-clockwise seen from outside, so the face normal (b - a) x (c - a)
// points out of solid material. Procedural scenes are unions of closed solids.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/scene/aabb.h"

namespace skytopia::scene {

struct CollisionMesh {
  using Triangle = std::array<uint32_t, 3>;
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Triangle> triangles;

  size_t triangle_count() const { return triangles.size(); }
  Aabb bounds() const;
  /// Appends `other`, offsetting its indices.
  void append(const CollisionMesh& other);
  /// Throws core::InputError naming `source` when an index is out of range, a vertex is not finite
  /// or the mesh is empty, or a triangle repeats a vertex index. Zero-area triangles with distinct
  /// indices are allowed (real reconstructions have them); the SDF ignores them.
  void validate(const std::string& source) const;
  /// Total surface area, m^2.
  double area() const;
};

}  // namespace skytopia::scene
