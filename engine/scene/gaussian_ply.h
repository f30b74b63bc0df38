// 3D Gaussian Splatting scenes in the INRIA PLY layout (the one gaussian-splatting's train.py
// writes).
//
//   scene::GaussianCloud cloud = scene::read_gaussian_ply("point_cloud.ply");
//   scene::write_gaussian_ply(cloud, "gaussians.ply");   // opens in other 3DGS viewers
//
// Vertex properties, found by name: x y z, optional nx ny nz, f_dc_0..2, f_rest_0..N-1 (N = 0, 9,
// 24 or 45 for SH degree 0..3), opacity, scale_0..2, rot_0..3 (w first). Other properties are
// ignored. The file holds pre-activation values; reading applies the INRIA activations (opacity =
// sigmoid, scale = exp, rotation = normalise) and writing inverts them.
#pragma once

#include <string>

#include "engine/scene/gaussian_cloud.h"

namespace skytopia::scene {

/// Reads an INRIA-layout PLY (ascii or binary). Throws core::InputError naming `path` when the file
/// is missing or malformed, a property is missing, the f_rest count is not 0, 9, 24 or 45, a value
/// is NaN or infinite, or a rotation has zero length.
GaussianCloud read_gaussian_ply(const std::string& path);

/// Writes `cloud` as binary little-endian INRIA PLY, with zero normals and f_rest only for degree >
/// 0. Opacities of exactly 0 or 1 are clamped so their logits stay finite. Throws core::InputError
/// when `path` cannot be written.
void write_gaussian_ply(const GaussianCloud& cloud, const std::string& path);

}  // namespace skytopia::scene
