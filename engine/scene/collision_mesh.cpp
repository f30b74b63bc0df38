#include "engine/scene/collision_mesh.h"

#include <Eigen/Geometry>
#include <cmath>

#include "engine/core/error.h"

namespace skytopia::scene {

Aabb CollisionMesh::bounds() const {
  Aabb box = Aabb::empty();
  for (const auto& v : vertices) box.extend(v);
  return box;
}

void CollisionMesh::append(const CollisionMesh& other) {
  const auto offset = static_cast<uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const auto& t : other.triangles)
    triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

void CollisionMesh::validate(const std::string& source) const {
  if (vertices.empty() || triangles.empty())
    throw core::InputError(source, "mesh has no triangles");
  for (size_t i = 0; i < vertices.size(); ++i) {
    if (!vertices[i].allFinite())
      throw core::InputError(source, "vertex " + std::to_string(i) + " is not finite");
  }
  for (size_t i = 0; i < triangles.size(); ++i) {
    const auto& t = triangles[i];
    for (uint32_t k : t) {
      if (k >= vertices.size())
        throw core::InputError(source, "triangle " + std::to_string(i) + " uses vertex " +
                                           std::to_string(k) + " but the mesh has " +
                                           std::to_string(vertices.size()));
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      throw core::InputError(source,
                             "triangle " + std::to_string(i) + " is degenerate (repeats vertex " +
                                 std::to_string(t[0] == t[1] || t[0] == t[2] ? t[0] : t[1]) + ")");
  }
}

double CollisionMesh::area() const {
  double sum = 0.0;
  for (const auto& t : triangles) {
    sum += 0.5 * (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
  }
  return sum;
}

}  // namespace skytopia::scene
