#include "engine/scene/gaussian_io.h"

#include <filesystem>

#include "engine/core/error.h"
#include "engine/scene/gaussian_ply.h"
#include "engine/scene/ply_format.h"
#include "engine/scene/splat_reader.h"

namespace skytopia::scene {

GaussianCloud read_gaussians(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".ply") return read_gaussian_ply(path);
  if (ext == ".splat") return read_splat(path);
  throw core::InputError(path, "unknown extension '" +
                                   std::filesystem::path(path).extension().string() +
                                   "' (expected .ply or .splat)");
}

}  // namespace skytopia::scene
