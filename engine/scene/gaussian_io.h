// One entry point for Gaussian scene files, whatever their format.
//
//   scene::GaussianCloud cloud = scene::read_gaussians(path);   // .ply (INRIA) or .splat
//
// The format is chosen by the file's extension, ignoring case.
#pragma once

#include <string>

#include "engine/scene/gaussian_cloud.h"

namespace skytopia::scene {

/// Reads `path` with read_gaussian_ply (.ply) or read_splat (.splat). Throws core::InputError
/// naming `path` for any other extension, a file that cannot be opened, or malformed content.
GaussianCloud read_gaussians(const std::string& path);

}  // namespace skytopia::scene
