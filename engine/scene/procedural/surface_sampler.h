// Puts flat, textured Gaussians on the visible surfaces of a mesh.
//
//   std::vector<procedural::SurfacePatch> patches = procedural::visible_patches(mesh, bounds);
//   double area = procedural::patch_area(patches);
//   GaussianCloud cloud = procedural::sample_surface(patches, mesh, triangle_material, materials,
//                                                    200'000, seed);
//
// Only what the drone can see gets Gaussians: each triangle is clipped to the flight volume and
// dropped when the whole volume lies behind its plane (the underside of the floor slab, the outer
// faces of walls, the bottoms of things standing on the floor). Positions are drawn with
// probability proportional to area, so the density, and hence the look, is the same on every
// surface.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/scene/aabb.h"
#include "engine/scene/collision_mesh.h"
#include "engine/scene/gaussian_cloud.h"
#include "engine/scene/procedural/texture.h"

namespace skytopia::scene::procedural {

/// A triangle covering part of mesh triangle `triangle`, inside the bounds and facing into them.
struct SurfacePatch {
  Eigen::Vector3f a, b, c;
  uint32_t triangle = 0;
};

/// The parts of `mesh` that can be seen from inside `bounds` (see the file comment), as triangles.
std::vector<SurfacePatch> visible_patches(const CollisionMesh& mesh, const Aabb& bounds);

/// Total area of the patches, m^2.
double patch_area(std::span<const SurfacePatch> patches);

/// Tangential standard deviation of a Gaussian when `count` of them cover `area` m^2: the mean
/// spacing. Positions are random (Poisson), not on a grid, so anything narrower leaves holes where
/// the background shows through; at one spacing the mean transmittance is ~0.3%.
float tangential_sigma(double area, size_t count);

/// Exactly `count` Gaussians on `patches`, deterministic in `seed`. Each is flat along its surface
/// normal (sigma_normal = 0.1 sigma_tangential), rotated so that its local z axis is the outward
/// normal, nearly opaque, and coloured by the material of its triangle averaged over its footprint
/// (SH degree 0).
/// `source_triangle`, when given, receives the mesh triangle of each Gaussian.
GaussianCloud sample_surface(std::span<const SurfacePatch> patches, const CollisionMesh& mesh,
                             std::span<const uint16_t> triangle_material,
                             std::span<const Material> materials, size_t count, uint64_t seed,
                             std::vector<uint32_t>* source_triangle = nullptr);

}  // namespace skytopia::scene::procedural
