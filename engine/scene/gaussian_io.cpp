#include "engine/scene/gaussian_io.h"

#include <filesystem>

#include "engine/core/error.h"
#include "engine/scene/gaussian_ply.h"
#include "engine/scene/ply_format.h"
#include "engine/scene/splat_reader.h"

namespace skytopia::scene {

void resize_for_reading(GaussianCloud* cloud, size_t n) {
  SKY_ASSERT(cloud->size() == 0);
  reserve_huge_pages(&cloud->positions, n);
  reserve_huge_pages(&cloud->scales, n);
  reserve_huge_pages(&cloud->rotations, n);
  reserve_huge_pages(&cloud->opacities, n);
  reserve_huge_pages(&cloud->sh, n * cloud->sh_stride());
  cloud->resize(n);
}

GaussianCloud read_gaussians(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".ply") return read_gaussian_ply(path);
  if (ext == ".splat") return read_splat(path);
  throw core::InputError(path, "unknown extension '" +
                                   std::filesystem::path(path).extension().string() +
                                   "' (expected .ply or .splat)");
}

}  // namespace skytopia::scene
