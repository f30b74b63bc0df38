#include "engine/scene/gaussian_cloud.h"

#include "engine/core/error.h"
#include "engine/core/memory.h"

namespace skytopia::scene {

void GaussianCloud::resize(size_t n) {
  // Readers size a fresh cloud to millions of Gaussians; filling it is mostly page faults.
  if (positions.empty()) {
    core::reserve_huge_pages(&positions, n);
    core::reserve_huge_pages(&scales, n);
    core::reserve_huge_pages(&rotations, n);
    core::reserve_huge_pages(&opacities, n);
    core::reserve_huge_pages(&sh, n * sh_stride());
  }
  positions.resize(n, Eigen::Vector3f::Zero());
  scales.resize(n, Eigen::Vector3f::Zero());
  rotations.resize(n, Eigen::Vector4f(1.f, 0.f, 0.f, 0.f));
  opacities.resize(n, 0.f);
  sh.resize(n * sh_stride(), 0.f);
}

bool GaussianCloud::consistent() const {
  const size_t n = positions.size();
  return sh_degree >= 0 && sh_degree <= 3 && scales.size() == n && rotations.size() == n &&
         opacities.size() == n && sh.size() == n * sh_stride();
}

Aabb GaussianCloud::bounds() const {
  Aabb box = Aabb::empty();
  for (const auto& p : positions) box.extend(p);
  return box;
}

void GaussianCloud::append(const GaussianCloud& other) {
  SKY_DEMAND(other.sh_degree == sh_degree);
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  scales.insert(scales.end(), other.scales.begin(), other.scales.end());
  rotations.insert(rotations.end(), other.rotations.begin(), other.rotations.end());
  opacities.insert(opacities.end(), other.opacities.begin(), other.opacities.end());
  sh.insert(sh.end(), other.sh.begin(), other.sh.end());
}

}  // namespace skytopia::scene
