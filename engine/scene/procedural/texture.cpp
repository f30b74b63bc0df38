#include "engine/scene/procedural/texture.h"

#include <algorithm>
#include <cmath>

namespace skytopia::scene::procedural {
namespace {

using Eigen::Vector3f;

// A coordinate hash, not a random stream: texture colour must be a pure function of position.
uint32_t hash(int x, int y, int z, uint32_t seed) {
  uint32_t h = seed * 0x9E3779B1u;
  h ^= static_cast<uint32_t>(x) * 0x85EBCA77u;
  h = (h << 13) | (h >> 19);
  h ^= static_cast<uint32_t>(y) * 0xC2B2AE3Du;
  h = (h << 13) | (h >> 19);
  h ^= static_cast<uint32_t>(z) * 0x27D4EB2Fu;
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  h *= 0x297A2D39u;
  h ^= h >> 15;
  return h;
}

float unit(uint32_t h) { return static_cast<float>(h >> 8) * (1.f / 16777216.f); }
float cell_hash(int x, int y, int z, uint32_t seed) { return unit(hash(x, y, z, seed)); }

float fract(float x) { return x - std::floor(x); }
int cell(float x) { return static_cast<int>(std::floor(x)); }

// Octaves of value noise, normalised back to [0, 1].
float fbm(const Vector3f& p, int octaves, uint32_t seed) {
  float sum = 0.f, amp = 1.f, norm = 0.f;
  Vector3f q = p;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * value_noise(q, seed + 101u * static_cast<uint32_t>(o));
    norm += amp;
    amp *= 0.5f;
    q *= 2.03f;  // not exactly 2, so lattice artefacts of the octaves do not line up
  }
  return sum / norm;
}

// Surface coordinates: (x, y) on floors and ceilings, (along the wall, z) on walls.
Eigen::Vector2f surface_uv(const Vector3f& p, const Vector3f& n) {
  if (std::abs(n.z()) > 0.7f) return {p.x(), p.y()};
  const Eigen::Vector2f t = Eigen::Vector2f(-n.y(), n.x()).normalized();
  return {t.x() * p.x() + t.y() * p.y(), p.z()};
}

Vector3f tone(const Vector3f& c, float factor) { return c * factor; }

Vector3f plain(const Material& m, const Vector3f& p) {
  const float f = fbm(p / m.scale, 3, m.seed);
  return tone(m.base, 1.f + m.contrast * (2.f * f - 1.f));
}

Vector3f concrete(const Material& m, const Vector3f& p) {
  const float f = fbm(p / m.scale, 4, m.seed);
  Vector3f c = tone(m.base, 1.f + m.contrast * (2.f * f - 1.f));
  const float pores = value_noise(p * (12.f / m.scale), m.seed + 7u);
  if (pores > 0.78f) c = c.cwiseProduct(Vector3f::Constant(0.75f));
  return c;
}

// Running bond shared by bricks and paving slabs: cell ids and the distance to the nearest joint.
struct Bond {
  int col, row;
  float joint;  // metres to the nearest joint line
};
Bond running_bond(const Eigen::Vector2f& uv, float length, float height) {
  const int row = cell(uv.y() / height);
  const float u = uv.x() / length + ((row & 1) ? 0.5f : 0.f);
  const int col = cell(u);
  const float fu = fract(u) * length, fv = fract(uv.y() / height) * height;
  const float joint = std::min({fu, length - fu, fv, height - fv});
  return {col, row, joint};
}

Vector3f brick(const Material& m, const Vector3f& p, const Vector3f& n) {
  const float length = m.scale, height = m.scale * 0.36f;
  const Bond b = running_bond(surface_uv(p, n), length, height);
  const float grain = value_noise(p * (40.f / m.scale), m.seed + 3u);
  if (b.joint < 0.045f * length) return tone(m.accent, 0.9f + 0.2f * grain);
  const float h = cell_hash(b.col, b.row, 0, m.seed);
  return tone(m.base, 1.f + m.contrast * (2.f * h - 1.f) + 0.1f * (grain - 0.5f));
}

Vector3f planks(const Material& m, const Vector3f& p, const Vector3f& n) {
  const Eigen::Vector2f uv = surface_uv(p, n);
  const float width = m.scale;
  const int row = cell(uv.y() / width);
  const float board = width * (5.f + 4.f * cell_hash(row, 1, 0, m.seed));
  const float shifted = uv.x() / board + cell_hash(row, 2, 0, m.seed);
  const int col = cell(shifted);
  const float fv = fract(uv.y() / width) * width;
  const float fu = fract(shifted) * board;
  if (std::min({fv, width - fv}) < 0.03f * width || std::min(fu, board - fu) < 0.015f * width)
    return m.accent;
  const float board_tone = cell_hash(col, row, 3, m.seed) - 0.5f;
  // Grain runs along the board: stretched noise, fast across it and slow along it.
  const float grain =
      fbm(Vector3f(uv.x() * 1.5f / width, uv.y() * 18.f / width, static_cast<float>(row)), 3,
          m.seed + 5u) -
      0.5f;
  return tone(m.base, 1.f + m.contrast * (1.2f * board_tone + 1.4f * grain));
}

Vector3f tiles(const Material& m, const Vector3f& p, const Vector3f& n) {
  const Eigen::Vector2f uv = surface_uv(p, n) / m.scale;
  const float fu = fract(uv.x()), fv = fract(uv.y());
  if (std::min({fu, 1.f - fu, fv, 1.f - fv}) < 0.035f) return m.accent;
  const float h = cell_hash(cell(uv.x()), cell(uv.y()), 0, m.seed);
  const float speck = value_noise(p * (30.f / m.scale), m.seed + 9u);
  return tone(m.base, 1.f + m.contrast * (2.f * h - 1.f) + 0.06f * (speck - 0.5f));
}

Vector3f asphalt(const Material& m, const Vector3f& p) {
  const float patches = fbm(p / (20.f * m.scale), 3, m.seed);
  const float grit = value_noise(p / m.scale, m.seed + 1u);
  Vector3f c = tone(m.base, 1.f + m.contrast * (1.2f * (patches - 0.5f) + 0.8f * (grit - 0.5f)));
  if (value_noise(p * (1.7f / m.scale), m.seed + 2u) > 0.8f) c = 0.5f * (c + m.accent);
  return c;
}

Vector3f pavement(const Material& m, const Vector3f& p, const Vector3f& n) {
  const Bond b = running_bond(surface_uv(p, n), m.scale, 0.66f * m.scale);
  if (b.joint < 0.025f * m.scale) return m.accent;
  const float h = cell_hash(b.col, b.row, 0, m.seed);
  const float stain = fbm(p / (6.f * m.scale), 3, m.seed + 4u);
  return tone(m.base, 1.f + m.contrast * (1.4f * (h - 0.5f) + 0.8f * (stain - 0.5f)));
}

Vector3f facade(const Material& m, const Vector3f& p, const Vector3f& n) {
  const Eigen::Vector2f uv = surface_uv(p, n);
  const float storey = m.scale, bay = 0.9f * m.scale;
  const int floor_index = cell(uv.y() / storey);
  const float fu = fract(uv.x() / bay), fv = fract(uv.y() / storey);
  // Shop fronts on the ground floor are wider and taller than the windows above.
  const bool ground = floor_index == 0;
  const float u0 = ground ? 0.08f : 0.28f, u1 = ground ? 0.92f : 0.72f;
  const float v0 = ground ? 0.08f : 0.3f, v1 = ground ? 0.78f : 0.82f;
  const float wall = fbm(p / 2.f, 3, m.seed);
  Vector3f wall_colour = tone(m.base, 1.f + m.contrast * (2.f * wall - 1.f));
  if (fu < u0 || fu > u1 || fv < v0 || fv > v1) return wall_colour;
  const float frame = 0.03f;
  if (fu < u0 + frame || fu > u1 - frame || fv < v0 + frame || fv > v1 - frame)
    return tone(m.base, 1.35f);
  // Glass brightens towards the top (sky reflection) and varies per window (blinds, lights).
  const float lit = cell_hash(cell(uv.x() / bay), floor_index, 0, m.seed);
  return tone(m.accent, 0.7f + 0.6f * (fv - v0) / (v1 - v0) + 0.4f * (lit - 0.5f));
}

Vector3f bark(const Material& m, const Vector3f& p) {
  const float k = 1.f / m.scale;
  const float ridges = fbm(Vector3f(p.x() * 6.f * k, p.y() * 6.f * k, p.z() * 0.8f * k), 3, m.seed);
  const float furrow = smoothstep(0.35f, 0.6f, ridges);
  const Vector3f c = m.accent + furrow * (m.base - m.accent);
  const float moss = fbm(p * (0.7f * k), 2, m.seed + 8u);
  return tone(c, 1.f + m.contrast * (moss - 0.5f));
}

Vector3f foliage(const Material& m, const Vector3f& p) {
  const float leaves = fbm(p / m.scale, 3, m.seed);
  const float mix = smoothstep(0.4f, 0.65f, value_noise(p / (3.f * m.scale), m.seed + 6u));
  Vector3f c = m.base + mix * (m.accent - m.base);
  c = tone(c, 1.f + m.contrast * (2.f * leaves - 1.f));
  if (leaves < 0.32f) c *= 0.45f;  // gaps between clumps read as shadow
  return c;
}

Vector3f grass(const Material& m, const Vector3f& p) {
  const float blades = value_noise(p / m.scale, m.seed);
  const float patch = smoothstep(0.55f, 0.75f, fbm(p / (40.f * m.scale), 3, m.seed + 3u));
  const Vector3f c = m.base + patch * (m.accent - m.base);
  return tone(c, 1.f + m.contrast * (2.f * blades - 1.f));
}

Vector3f soil(const Material& m, const Vector3f& p) {
  const float f = fbm(p / m.scale, 4, m.seed);
  Vector3f c = tone(m.base, 1.f + m.contrast * (2.f * f - 1.f));
  if (value_noise(p * (8.f / m.scale), m.seed + 2u) > 0.8f) c = m.accent;
  return c;
}

}  // namespace

std::string_view texture_name(TextureKind kind) {
  switch (kind) {
    case TextureKind::kPlain:
      return "plain";
    case TextureKind::kConcrete:
      return "concrete";
    case TextureKind::kBrick:
      return "brick";
    case TextureKind::kPlanks:
      return "planks";
    case TextureKind::kTiles:
      return "tiles";
    case TextureKind::kAsphalt:
      return "asphalt";
    case TextureKind::kPavement:
      return "pavement";
    case TextureKind::kFacade:
      return "facade";
    case TextureKind::kBark:
      return "bark";
    case TextureKind::kFoliage:
      return "foliage";
    case TextureKind::kGrass:
      return "grass";
    case TextureKind::kSoil:
      return "soil";
  }
  return "unknown";
}

float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.f, 1.f);
  return t * t * (3.f - 2.f * t);
}

float value_noise(const Vector3f& p, uint32_t seed) {
  const int x = cell(p.x()), y = cell(p.y()), z = cell(p.z());
  const float fx = smoothstep(0.f, 1.f, p.x() - static_cast<float>(x));
  const float fy = smoothstep(0.f, 1.f, p.y() - static_cast<float>(y));
  const float fz = smoothstep(0.f, 1.f, p.z() - static_cast<float>(z));
  auto h = [&](int dx, int dy, int dz) { return cell_hash(x + dx, y + dy, z + dz, seed); };
  auto lerp = [](float a, float b, float t) { return a + t * (b - a); };
  const float x00 = lerp(h(0, 0, 0), h(1, 0, 0), fx), x10 = lerp(h(0, 1, 0), h(1, 1, 0), fx);
  const float x01 = lerp(h(0, 0, 1), h(1, 0, 1), fx), x11 = lerp(h(0, 1, 1), h(1, 1, 1), fx);
  return lerp(lerp(x00, x10, fy), lerp(x01, x11, fy), fz);
}

namespace {

// The colour of the material's pattern, before the detail every capture shows.
Vector3f pattern(const Material& m, const Vector3f& p, const Vector3f& n) {
  Vector3f c = m.base;
  switch (m.kind) {
    case TextureKind::kPlain:
      c = plain(m, p);
      break;
    case TextureKind::kConcrete:
      c = concrete(m, p);
      break;
    case TextureKind::kBrick:
      c = brick(m, p, n);
      break;
    case TextureKind::kPlanks:
      c = planks(m, p, n);
      break;
    case TextureKind::kTiles:
      c = tiles(m, p, n);
      break;
    case TextureKind::kAsphalt:
      c = asphalt(m, p);
      break;
    case TextureKind::kPavement:
      c = pavement(m, p, n);
      break;
    case TextureKind::kFacade:
      c = facade(m, p, n);
      break;
    case TextureKind::kBark:
      c = bark(m, p);
      break;
    case TextureKind::kFoliage:
      c = foliage(m, p);
      break;
    case TextureKind::kGrass:
      c = grass(m, p);
      break;
    case TextureKind::kSoil:
      c = soil(m, p);
      break;
  }
  return c;
}

// What a capture shows at the scale a drone sees from 1-5 m beyond the pattern: a fine grain of
// a few centimetres, and wear and grime in patches of a metre or two. Weak surfaces keep neither,
// since their being near-uniform is the point of them.
float detail(const Material& m, const Vector3f& p) {
  if (weakly_textured(m)) return 1.f;
  const float grain = fbm(p * (1.f / 0.05f), 2, m.seed + 977u) - 0.5f;
  const float grime = smoothstep(0.55f, 0.8f, fbm(p * (1.f / 1.6f), 3, m.seed + 1543u));
  return (1.f + 0.14f * grain) * (1.f - 0.12f * grime);
}

}  // namespace

Vector3f shade(const Material& m, const Vector3f& p, const Vector3f& n) {
  return (pattern(m, p, n) * detail(m, p)).cwiseMax(0.f).cwiseMin(1.f);
}

}  // namespace skytopia::scene::procedural
