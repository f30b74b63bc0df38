#include "engine/scene/procedural/layout.h"

#include <cmath>

#include "engine/core/error.h"

namespace skytopia::scene::procedural {

Eigen::Vector2f yawed_half(const Eigen::Vector2f& half, float yaw) {
  const float c = std::abs(std::cos(yaw)), s = std::abs(std::sin(yaw));
  return {c * half.x() + s * half.y(), s * half.x() + c * half.y()};
}

uint16_t SceneLayout::add_material(const Material& m) {
  SKY_DEMAND(materials.size() < 0xFFFFu);
  materials.push_back(m);
  return static_cast<uint16_t>(materials.size() - 1);
}

bool FloorPlan::fits(const Rect& r, float gap, const Rect& within) const {
  if (!within.contains(r)) return false;
  for (const auto& t : taken_) {
    if (t.near(r, gap)) return false;
  }
  return true;
}

std::optional<Eigen::Vector2f> FloorPlan::place(const Eigen::Vector2f& half, float gap,
                                                core::Rng& rng, const Rect& within, int tries) {
  const Eigen::Vector2f lo = within.min + half, hi = within.max - half;
  if ((lo.array() > hi.array()).any()) return std::nullopt;
  for (int i = 0; i < tries; ++i) {
    const Eigen::Vector2f c = uniform2(rng, lo, hi);
    const Rect r = Rect::around(c, half);
    if (fits(r, gap, within)) {
      take(r);
      return c;
    }
  }
  return std::nullopt;
}

Eigen::Vector2f uniform2(core::Rng& rng, const Eigen::Vector2f& lo, const Eigen::Vector2f& hi) {
  const float x = rng.uniform(lo.x(), hi.x());
  const float y = rng.uniform(lo.y(), hi.y());
  return {x, y};
}

Eigen::Vector3f uniform3(core::Rng& rng, float lo, float hi) {
  const float x = rng.uniform(lo, hi);
  const float y = rng.uniform(lo, hi);
  const float z = rng.uniform(lo, hi);
  return {x, y, z};
}

Eigen::Vector3f jitter(const Eigen::Vector3f& c, float amount, core::Rng& rng) {
  Eigen::Vector3f out;
  for (int k = 0; k < 3; ++k) out[k] = c[k] * (1.f + rng.uniform(-amount, amount));
  return out.cwiseMax(0.f).cwiseMin(1.f);
}

Material make_material(TextureKind kind, const Eigen::Vector3f& base, const Eigen::Vector3f& accent,
                       float scale, float contrast, core::Rng& rng) {
  const Eigen::Vector3f b = jitter(base, 0.06f, rng);
  return {kind, b, accent, scale, contrast, static_cast<uint32_t>(rng.next() >> 32)};
}

}  // namespace skytopia::scene::procedural
