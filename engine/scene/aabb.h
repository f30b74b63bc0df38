// An axis-aligned box in world coordinates (metres).
//
//   scene::Aabb box = scene::Aabb::empty();
//   box.extend(p);
//   if (box.contains(q)) ...
#pragma once

#include <Eigen/Core>
#include <limits>

namespace skytopia::scene {

struct Aabb {
  Eigen::Vector3f min{0.f, 0.f, 0.f};
  Eigen::Vector3f max{0.f, 0.f, 0.f};

  static Aabb empty() {
    const float inf = std::numeric_limits<float>::infinity();
    return {Eigen::Vector3f::Constant(inf), Eigen::Vector3f::Constant(-inf)};
  }
  bool is_empty() const { return (min.array() > max.array()).any(); }
  void extend(const Eigen::Vector3f& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void extend(const Aabb& b) {
    min = min.cwiseMin(b.min);
    max = max.cwiseMax(b.max);
  }
  bool contains(const Eigen::Vector3f& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  Eigen::Vector3f size() const { return max - min; }
  Eigen::Vector3f center() const { return 0.5f * (min + max); }
};

}  // namespace skytopia::scene
