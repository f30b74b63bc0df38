// Collision meshes in Wavefront OBJ and PLY files.
//
//   scene::CollisionMesh mesh = scene::read_mesh("collision.ply");   // or .obj; validated
//   scene::write_mesh(mesh, "collision.obj");
//
// Polygons are fan-triangulated, keeping their winding. Only positions and faces are read: normals,
// texture coordinates, groups, materials and any other PLY properties are ignored.
#pragma once

#include <string>

#include "engine/scene/collision_mesh.h"

namespace skytopia::scene {

/// Reads an .obj (v and f lines; f in the forms i, i/j, i//k, i/j/k, negative indices relative) or
/// .ply (vertex x y z, face list vertex_indices or vertex_index) mesh, by extension ignoring case,
/// then validates it. Throws core::InputError naming `path`, with the line number for OBJ.
CollisionMesh read_mesh(const std::string& path);

/// Writes `mesh` as binary little-endian PLY (.ply, faces as `list uchar int vertex_indices`) or as
/// OBJ text (.obj), by extension. Throws core::InputError for another extension or a failed write.
void write_mesh(const CollisionMesh& mesh, const std::string& path);

}  // namespace skytopia::scene
