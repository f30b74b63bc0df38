// What a scene family generator builds, and the floor plan it uses to keep obstacles apart.
//
//   procedural::SceneLayout out;
//   uint16_t wood = out.add_material({TextureKind::kPlanks, ...});
//   procedural::FloorPlan plan({{0.5f, 0.5f}, {9.5f, 7.5f}});
//   if (auto c = plan.place({0.4f, 0.3f}, 0.7f, rng)) out.mesh.add_box(...);  // 0.8 x 0.6 m crate
//
// Obstacles are spaced by their footprints' bounding rectangles: every placed rectangle keeps a gap
// of at least `gap` metres to every other one, which is what keeps the flight band navigable (a gap
// wider than the drone plus twice the footprint inflation of the navigable-area rule).
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "engine/core/rng.h"
#include "engine/scene/aabb.h"
#include "engine/scene/procedural/mesh_builder.h"
#include "engine/scene/procedural/texture.h"

namespace skytopia::scene::procedural {

/// An axis-aligned rectangle on the ground plane, metres.
struct Rect {
  Eigen::Vector2f min{0.f, 0.f};
  Eigen::Vector2f max{0.f, 0.f};

  static Rect around(const Eigen::Vector2f& centre, const Eigen::Vector2f& half) {
    return {centre - half, centre + half};
  }
  Eigen::Vector2f centre() const { return 0.5f * (min + max); }
  Eigen::Vector2f size() const { return max - min; }
  /// Whether `r` lies inside, give or take rounding (0.1 mm).
  bool contains(const Rect& r) const {
    return (r.min.array() >= min.array() - 1e-4f).all() &&
           (r.max.array() <= max.array() + 1e-4f).all();
  }
  /// Whether the two rectangles come closer than `gap` (overlapping counts).
  bool near(const Rect& r, float gap) const {
    return r.min.x() < max.x() + gap && min.x() < r.max.x() + gap && r.min.y() < max.y() + gap &&
           min.y() < r.max.y() + gap;
  }
  Rect shrunk(float d) const {
    return {min + Eigen::Vector2f::Constant(d), max - Eigen::Vector2f::Constant(d)};
  }
};

/// Half-extents of the bounding rectangle of a `half`-sized rectangle turned by `yaw`.
Eigen::Vector2f yawed_half(const Eigen::Vector2f& half, float yaw);

/// A family generator's output: geometry, materials and the flight volume.
struct SceneLayout {
  MeshBuilder mesh;
  std::vector<Material> materials;
  Aabb bounds;
  float flight_z_min = 0.8f;
  float flight_z_max = 2.f;

  uint16_t add_material(const Material& m);
};

/// Footprints taken so far, and random placement that respects them.
class FloorPlan {
 public:
  explicit FloorPlan(const Rect& area) : area_(area) {}

  const Rect& area() const { return area_; }
  /// True when `r` lies inside `within` and keeps `gap` from every taken footprint.
  bool fits(const Rect& r, float gap, const Rect& within) const;
  bool fits(const Rect& r, float gap) const { return fits(r, gap, area_); }
  void take(const Rect& r) { taken_.push_back(r); }
  const std::vector<Rect>& taken() const { return taken_; }

  /// Tries `tries` uniform centres in `within` for a footprint of half-size `half`; takes and
  /// returns the first that fits.
  std::optional<Eigen::Vector2f> place(const Eigen::Vector2f& half, float gap, core::Rng& rng,
                                       const Rect& within, int tries = 40);
  std::optional<Eigen::Vector2f> place(const Eigen::Vector2f& half, float gap, core::Rng& rng) {
    return place(half, gap, rng, area_);
  }

 private:
  Rect area_;
  std::vector<Rect> taken_;
};

// Random draws go in separate statements (or these helpers) throughout the generators: C++ leaves
// the evaluation order of function arguments unspecified, so f(rng.uniform(), rng.uniform()) could
// give another scene under another compiler.

/// (U(lo.x, hi.x), U(lo.y, hi.y)), drawn in that order.
Eigen::Vector2f uniform2(core::Rng& rng, const Eigen::Vector2f& lo, const Eigen::Vector2f& hi);
/// Each component uniform in [lo, hi], drawn x, y, z.
Eigen::Vector3f uniform3(core::Rng& rng, float lo, float hi);

/// Uniform random colour jitter: each channel of `c` times (1 + U(-amount, amount)), clamped.
Eigen::Vector3f jitter(const Eigen::Vector3f& c, float amount, core::Rng& rng);

/// One of `options`, uniformly.
template <typename T, size_t N>
const T& pick(const std::array<T, N>& options, core::Rng& rng) {
  return options[static_cast<size_t>(rng.integer(0, static_cast<int>(N) - 1))];
}

/// A material with its base colour jittered by 6% and a fresh noise seed, so that two scenes (or
/// two objects) drawn from the same palette entry never look identical.
Material make_material(TextureKind kind, const Eigen::Vector3f& base, const Eigen::Vector3f& accent,
                       float scale, float contrast, core::Rng& rng);

}  // namespace skytopia::scene::procedural
