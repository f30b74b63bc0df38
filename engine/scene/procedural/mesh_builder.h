// Closed solids for procedural scenes, appended one by one into a collision mesh.
//
//   procedural::MeshBuilder b;
//   b.add_box({0, 0, -0.2f}, {8, 6, 0}, kFloor);                       // floor slab
//   b.add_prism({2, 2, 0}, {2, 2, 3}, 0.25f, 12, kConcrete);           // pillar
//   b.add_blob({4, 3, 1}, {0.5f, 0.5f, 0.4f}, 0.15f, rng, kFoliage);  // bush
//   CollisionMesh mesh = b.mesh();
//
// Every add_* call appends one closed, outward-wound solid (counter-clockwise seen from outside)
// with its own vertices, so solids never share vertices and label_solids() can recover them from
// the mesh alone. Solids may overlap: a scene is their union.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/core/rng.h"
#include "engine/scene/collision_mesh.h"

namespace skytopia::scene::procedural {

/// A tapered, wobbling tube: tree trunks, branches and fallen logs.
struct TrunkShape {
  Eigen::Vector3f base{0.f, 0.f, 0.f};
  Eigen::Vector3f axis{0.f, 0.f, 1.f};  ///< unit direction from base to top
  float length = 5.f;
  float radius_base = 0.25f;
  float radius_top = 0.12f;
  float flare = 0.3f;       ///< extra radius fraction at the root, fading over the lowest tenth
  float wobble = 0.05f;     ///< metres of lateral drift of the centre line per ring (random walk)
  float roughness = 0.08f;  ///< per-vertex radius noise as a fraction of the radius
  int rings = 10;           ///< segments along the axis
  int sides = 10;
};

class MeshBuilder {
 public:
  /// Axis-aligned box. Returns the index of the solid's first triangle.
  uint32_t add_box(const Eigen::Vector3f& min, const Eigen::Vector3f& max, uint16_t material);
  /// Box with half-extents `half` along the columns of `rotation` (a rotation matrix).
  uint32_t add_oriented_box(const Eigen::Vector3f& centre, const Eigen::Vector3f& half,
                            const Eigen::Matrix3f& rotation, uint16_t material);
  /// Box rotated by `yaw` radians about +z; the common case for furniture and vehicles.
  uint32_t add_yawed_box(const Eigen::Vector3f& centre, const Eigen::Vector3f& half, float yaw,
                         uint16_t material);
  /// Right prism with `sides` faces around the segment base..top; a cylinder for large `sides`.
  uint32_t add_prism(const Eigen::Vector3f& base, const Eigen::Vector3f& top, float radius,
                     int sides, uint16_t material);
  /// Irregular tapered tube; the randomness comes from `rng`.
  uint32_t add_trunk(const TrunkShape& shape, core::Rng& rng, uint16_t material);
  /// Ellipsoid with semi-axes `radii`; `lumpiness` in [0, 0.4] adds smooth bumps (foliage, bushes,
  /// rocks) while keeping the surface star-shaped, hence closed and outward.
  uint32_t add_blob(const Eigen::Vector3f& centre, const Eigen::Vector3f& radii, float lumpiness,
                    core::Rng& rng, uint16_t material, int stacks = 8, int slices = 12);

  const CollisionMesh& mesh() const { return mesh_; }
  /// [triangles] material index of each triangle.
  const std::vector<uint16_t>& triangle_material() const { return material_; }
  size_t solid_count() const { return solids_; }

 private:
  // Rings run from bottom to top, each counter-clockwise about the axis from `bottom` to `top`;
  // the two poles close the ends with triangle fans.
  uint32_t add_ring_solid(const std::vector<std::vector<Eigen::Vector3f>>& rings,
                          const Eigen::Vector3f& bottom, const Eigen::Vector3f& top,
                          uint16_t material);
  void add_triangle(uint32_t a, uint32_t b, uint32_t c, uint16_t material);

  CollisionMesh mesh_;
  std::vector<uint16_t> material_;
  size_t solids_ = 0;
};

/// Sentinel label of a vertex that no triangle uses.
inline constexpr uint32_t kNoSolid = 0xFFFFFFFFu;

/// Labels every vertex with its connected component (its solid), numbered 0.. in order of first
/// vertex index; `*count` receives the number of solids.
std::vector<uint32_t> label_solids(const CollisionMesh& mesh, uint32_t* count);

/// Unit vectors u, v with (u, v, axis) right-handed and orthonormal; `axis` must be unit.
void tangent_frame(const Eigen::Vector3f& axis, Eigen::Vector3f* u, Eigen::Vector3f* v);

}  // namespace skytopia::scene::procedural
