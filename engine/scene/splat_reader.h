// Gaussian scenes in antimatter15's .splat format, the compact one web viewers stream.
//
//   scene::GaussianCloud cloud = scene::read_splat("garden.splat");   // sh_degree 0
//
// Each splat is 32 bytes, little endian: float32 position[3], float32 scale[3] (linear, not log),
// uint8 rgba[4], uint8 rotation[4] quantised as q * 128 + 128 in the order w, x, y, z. Colour and
// opacity are 8-bit, so there is no view-dependent colour: the result has SH degree 0.
#pragma once

#include <string>

#include "engine/scene/gaussian_cloud.h"

namespace skytopia::scene {

/// Bytes per splat in a .splat file.
inline constexpr size_t kSplatBytes = 32;

/// Reads a .splat file. Throws core::InputError naming `path` when it cannot be opened, is empty or
/// not a whole number of splats, holds a NaN or infinite value, or a rotation of zero length.
GaussianCloud read_splat(const std::string& path);

}  // namespace skytopia::scene
