// Procedural surface textures: the colour of a material at a point on a surface.
//
//   procedural::Material brick{procedural::TextureKind::kBrick, {0.55f, 0.25f, 0.18f},
//                              {0.75f, 0.72f, 0.66f}, 0.24f, 0.25f, 7};
//   Eigen::Vector3f rgb = procedural::shade(brick, point, normal);  // in [0, 1]
//
// Textures are pure functions of (material, point, normal): no state, no random stream, so a
// surface looks the same however many Gaussians are put on it and in whatever order. Patterns that
// belong to a surface (bricks, planks, windows) are laid out in surface coordinates: (x, y) on
// horizontal faces, (along the wall, z) on vertical ones, so walls at any yaw keep level courses.
// Organic ones (bark, foliage, noise) use the 3D point, which needs no parametrisation. Every
// surface but the weakly textured ones also gets a grain of a few centimetres and patches of wear
// and grime a metre or two across: the detail a camera 1-5 m away sees on real surfaces.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string_view>

namespace skytopia::scene::procedural {

enum class TextureKind : uint8_t {
  kPlain,     ///< paint or plaster: a faint large-scale mottle; weakly textured on purpose
  kConcrete,  ///< mottled noise with small dark pores
  kBrick,     ///< running bond; scale = brick length, accent = mortar
  kPlanks,    ///< floor boards along x (or along the wall); scale = board width, accent = gaps
  kTiles,     ///< square tiles; scale = tile size, accent = grout
  kAsphalt,   ///< fine aggregate with lighter stones; accent = stone colour
  kPavement,  ///< rectangular slabs in running bond; scale = slab size, accent = joints
  kFacade,    ///< wall with a grid of windows; scale = storey height, accent = glass
  kBark,      ///< vertical ridges and furrows; accent = furrow colour
  kFoliage,   ///< leaf clumps with dark gaps; accent = second leaf (or flower) colour
  kGrass,     ///< fine blades with patches of accent (dry grass or soil)
  kSoil,      ///< earth with pebbles; accent = pebble colour
};

/// Lower-case name, e.g. "brick".
std::string_view texture_name(TextureKind kind);

/// How a surface looks. Colours are rgb in [0, 1].
struct Material {
  TextureKind kind = TextureKind::kPlain;
  Eigen::Vector3f base{0.7f, 0.7f, 0.7f};    ///< dominant colour
  Eigen::Vector3f accent{0.4f, 0.4f, 0.4f};  ///< second colour; its role depends on `kind`
  float scale = 1.f;      ///< metres per pattern unit (see TextureKind); noise feature size
  float contrast = 0.2f;  ///< brightness variation, 0..1; at most kWeakContrast reads as untextured
  uint32_t seed = 0;      ///< decorrelates the noise of materials that share a kind
};

/// Contrast at or below which a kPlain surface counts as weakly textured.
inline constexpr float kWeakContrast = 0.05f;

/// True for the deliberately near-uniform surfaces (kPlain at low contrast).
inline bool weakly_textured(const Material& m) {
  return m.kind == TextureKind::kPlain && m.contrast <= kWeakContrast;
}

/// Colour of `m` at surface point `p` (world frame, metres) with unit outward normal `n`.
Eigen::Vector3f shade(const Material& m, const Eigen::Vector3f& p, const Eigen::Vector3f& n);

/// Hermite step from 0 at e0 to 1 at e1, clamped outside.
float smoothstep(float e0, float e1, float x);

/// Smooth value noise in [0, 1] with unit feature size; exposed for tests and for placing things.
float value_noise(const Eigen::Vector3f& p, uint32_t seed);

}  // namespace skytopia::scene::procedural
