#include "engine/scene/procedural/indoor.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "engine/core/rng.h"

namespace skytopia::scene::procedural {
namespace {

using Eigen::Vector2f;
using Eigen::Vector3f;

constexpr float kSlab = 0.2f;        // floor, ceiling and outer wall thickness
constexpr float kPartition = 0.15f;  // inner wall thickness
constexpr float kGap = 0.7f;      // between obstacles: 0.2 m drone + 2 x 0.1 m inflation + margin
constexpr float kDoorTop = 2.1f;  // above the flight band, so doorways are navigable

enum class Kind { kRoom, kCorridor, kLShape, kTwoRooms };

struct Palette {
  uint16_t floor, wall, ceiling, wood, crate, pillar, pot, foliage, light, door, metal;
  std::array<uint16_t, 4> art;
  std::array<uint16_t, 3> books;
};

Palette make_palette(SceneLayout* out, core::Rng& rng) {
  const std::array<Vector3f, 6> paint = {{{0.86f, 0.85f, 0.81f},
                                          {0.82f, 0.76f, 0.66f},
                                          {0.74f, 0.76f, 0.78f},
                                          {0.68f, 0.76f, 0.82f},
                                          {0.72f, 0.80f, 0.70f},
                                          {0.88f, 0.80f, 0.62f}}};
  const std::array<Vector3f, 4> wood = {
      {{0.55f, 0.38f, 0.22f}, {0.68f, 0.50f, 0.32f}, {0.42f, 0.28f, 0.18f}, {0.78f, 0.62f, 0.42f}}};
  const Vector3f dark(0.25f, 0.2f, 0.15f);
  Palette p;
  const double f = rng.uniform();
  if (f < 0.45) {
    const Vector3f c = pick(wood, rng);
    const float width = rng.uniform(0.12f, 0.22f);
    p.floor = out->add_material(make_material(TextureKind::kPlanks, c, dark, width, 0.25f, rng));
  } else if (f < 0.75) {
    const Vector3f c = pick(paint, rng) * 0.9f;
    const float size = rng.uniform(0.3f, 0.6f);
    p.floor = out->add_material(
        make_material(TextureKind::kTiles, c, {0.45f, 0.45f, 0.43f}, size, 0.12f, rng));
  } else {
    p.floor = out->add_material(make_material(TextureKind::kConcrete, {0.55f, 0.55f, 0.53f}, dark,
                                              rng.uniform(0.3f, 0.8f), 0.25f, rng));
  }
  // Most walls are plain paint, weakly textured on purpose: the paper's indoor captures have them.
  const double w = rng.uniform();
  if (w < 0.55) {
    const Vector3f c = pick(paint, rng);
    const float contrast = rng.uniform(0.015f, 0.04f);
    p.wall = out->add_material(make_material(TextureKind::kPlain, c, paint[0], 2.f, contrast, rng));
  } else if (w < 0.75) {
    p.wall = out->add_material(make_material(TextureKind::kBrick, {0.58f, 0.30f, 0.21f},
                                             {0.78f, 0.75f, 0.70f}, rng.uniform(0.3f, 0.4f), 0.25f,
                                             rng));
  } else if (w < 0.9) {
    p.wall = out->add_material(make_material(TextureKind::kConcrete, {0.62f, 0.62f, 0.6f}, dark,
                                             rng.uniform(0.4f, 1.2f), 0.2f, rng));
  } else {
    p.wall = out->add_material(make_material(TextureKind::kTiles, {0.85f, 0.86f, 0.84f},
                                             {0.55f, 0.55f, 0.55f}, rng.uniform(0.15f, 0.3f), 0.05f,
                                             rng));
  }
  p.ceiling = out->add_material(make_material(TextureKind::kPlain, {0.9f, 0.9f, 0.88f}, paint[0],
                                              3.f, rng.uniform(0.01f, 0.03f), rng));
  const Vector3f wood_colour = pick(wood, rng);
  p.wood =
      out->add_material(make_material(TextureKind::kPlanks, wood_colour, dark, 0.1f, 0.3f, rng));
  const TextureKind crate = rng.chance(0.5) ? TextureKind::kPlanks : TextureKind::kConcrete;
  p.crate = out->add_material(make_material(crate, {0.72f, 0.58f, 0.40f}, dark, 0.12f, 0.3f, rng));
  p.pillar = out->add_material(
      make_material(TextureKind::kConcrete, {0.7f, 0.7f, 0.68f}, dark, 0.5f, 0.15f, rng));
  p.pot = out->add_material(
      make_material(TextureKind::kConcrete, {0.70f, 0.40f, 0.26f}, dark, 0.2f, 0.12f, rng));
  p.foliage = out->add_material(make_material(TextureKind::kFoliage, {0.20f, 0.42f, 0.15f},
                                              {0.38f, 0.58f, 0.22f}, 0.05f, 0.4f, rng));
  p.light = out->add_material(
      make_material(TextureKind::kPlain, {0.98f, 0.97f, 0.92f}, paint[0], 1.f, 0.01f, rng));
  const Vector3f door_colour = pick(wood, rng) * 0.8f;
  p.door =
      out->add_material(make_material(TextureKind::kPlanks, door_colour, dark, 0.3f, 0.2f, rng));
  p.metal = out->add_material(
      make_material(TextureKind::kPlain, {0.35f, 0.36f, 0.38f}, paint[0], 0.5f, 0.05f, rng));
  const std::array<TextureKind, 4> art = {TextureKind::kFoliage, TextureKind::kTiles,
                                          TextureKind::kBrick, TextureKind::kConcrete};
  for (size_t i = 0; i < p.art.size(); ++i) {
    const Vector3f a = uniform3(rng, 0.1f, 0.9f);
    const Vector3f b = uniform3(rng, 0.1f, 0.9f);
    const float scale = rng.uniform(0.12f, 0.3f);
    p.art[i] = out->add_material(make_material(art[i], a, b, scale, 0.5f, rng));
  }
  for (auto& b : p.books) {
    const Vector3f c = uniform3(rng, 0.15f, 0.8f);
    b = out->add_material(make_material(TextureKind::kPlain, c, c, 0.2f, 0.1f, rng));
  }
  return p;
}

// A wall face seen from the room: `origin` + s * `along` runs over s in [0, length], and `inward`
// points into the room. Furniture against a wall is laid out in (s, depth) coordinates.
struct WallFace {
  Vector2f origin, along, inward;
  float length;

  Vector2f at(float s, float depth) const { return origin + s * along + depth * inward; }
  Rect rect(float s0, float s1, float p0, float p1) const {
    const Vector2f a = at(s0, p0), b = at(s1, p1);
    return {a.cwiseMin(b), a.cwiseMax(b)};
  }
};

void add_local_box(MeshBuilder* m, const WallFace& f, float s0, float s1, float p0, float p1,
                   float z0, float z1, uint16_t mat) {
  const Rect r = f.rect(s0, s1, p0, p1);
  m->add_box({r.min.x(), r.min.y(), z0}, {r.max.x(), r.max.y(), z1}, mat);
}

class Furnisher {
 public:
  Furnisher(MeshBuilder* mesh, const Palette& pal, float height, core::Rng* rng, FloorPlan* plan)
      : m_(*mesh), pal_(pal), h_(height), rng_(*rng), plan_(*plan) {}

  // A shelf unit with boxes on its boards, its back to the wall.
  bool shelf(const WallFace& f, float max_depth) {
    const float len = rng_.uniform(0.9f, 2.0f);
    const float depth = rng_.uniform(0.3f, max_depth);
    const float height = rng_.uniform(1.5f, std::min(2.2f, h_ - 0.3f));
    if (f.length < len + 0.2f) return false;
    const float s0 = rng_.uniform(0.1f, f.length - len - 0.1f);
    const Rect r = f.rect(s0, s0 + len, 0.f, depth);
    if (!plan_.fits(r, kGap)) return false;
    plan_.take(r);
    const float t = 0.03f;
    add_local_box(&m_, f, s0, s0 + t, 0.f, depth, 0.f, height, pal_.wood);
    add_local_box(&m_, f, s0 + len - t, s0 + len, 0.f, depth, 0.f, height, pal_.wood);
    const int boards = rng_.integer(4, 6);
    const float pitch = (height - t) / static_cast<float>(boards - 1);
    for (int k = 0; k < boards; ++k) {
      const float z = static_cast<float>(k) * pitch;
      add_local_box(&m_, f, s0 + t, s0 + len - t, 0.f, depth, z, z + t, pal_.wood);
      if (k + 1 == boards) break;
      // Boxes and books fill part of each board, leaving irregular gaps that read as depth.
      for (float s = s0 + t + 0.02f; s < s0 + len - t - 0.12f;) {
        const float bw = rng_.uniform(0.06f, 0.3f);
        if (s + bw > s0 + len - t - 0.02f) break;
        if (rng_.chance(0.7)) {
          const float bh = rng_.uniform(0.4f, 0.9f) * (pitch - t - 0.03f);
          const float bd = rng_.uniform(0.5f, 0.95f) * depth;
          add_local_box(&m_, f, s, s + bw, 0.01f, bd, z + t, z + t + bh,
                        pal_.books[static_cast<size_t>(rng_.integer(0, 2))]);
        }
        s += bw + rng_.uniform(0.005f, 0.1f);
      }
    }
    return true;
  }

  // A door leaf on the wall; it also keeps the floor in front of it clear.
  bool door(const WallFace& f) {
    const float width = rng_.uniform(0.85f, 1.0f);
    if (f.length < width + 0.4f) return false;
    const float s0 = rng_.uniform(0.2f, f.length - width - 0.2f);
    if (!plan_.fits(f.rect(s0, s0 + width, 0.f, 0.9f), 0.1f)) return false;
    plan_.take(f.rect(s0, s0 + width, 0.f, 0.9f));
    add_local_box(&m_, f, s0, s0 + width, 0.f, 0.04f, 0.f, 2.05f, pal_.door);
    add_local_box(&m_, f, s0 + width * 0.8f, s0 + width * 0.9f, 0.04f, 0.09f, 1.0f, 1.05f,
                  pal_.metal);
    return true;
  }

  // A picture or notice board: a strong texture cue on an otherwise plain wall.
  bool picture(const WallFace& f) {
    const float width = rng_.uniform(0.4f, 1.4f);
    const float height = rng_.uniform(0.3f, 0.9f);
    if (f.length < width + 0.4f) return false;
    const float s0 = rng_.uniform(0.2f, f.length - width - 0.2f);
    const Rect r = f.rect(s0, s0 + width, 0.f, 0.025f);
    if (!plan_.fits(r, 0.3f)) return false;
    plan_.take(r);
    const float zc = rng_.uniform(1.3f, 1.8f);
    add_local_box(&m_, f, s0, s0 + width, 0.f, 0.025f, zc - 0.5f * height, zc + 0.5f * height,
                  pal_.art[static_cast<size_t>(rng_.integer(0, 3))]);
    return true;
  }

  // One to three crates stacked with a little yaw; `within` bounds the footprint.
  bool crates(const Rect& within, float max_size) {
    struct Crate {
      Vector3f centre, half;
      float yaw;
    };
    std::vector<Crate> stack;
    const float s = rng_.uniform(0.35f, max_size);
    float z = 0.f;
    Vector2f half_fp(0.f, 0.f);
    const int n = rng_.integer(1, 3);
    for (int i = 0; i < n; ++i) {
      const float k = 1.f - 0.15f * static_cast<float>(i);
      Vector3f half = 0.5f * s * k * uniform3(rng_, 0.8f, 1.2f);
      half.z() *= 0.9f;
      const float yaw = rng_.uniform(-0.3f, 0.3f);
      const Vector2f off =
          i == 0 ? Vector2f::Zero()
                 : uniform2(rng_, Vector2f::Constant(-0.08f), Vector2f::Constant(0.08f));
      stack.push_back({{off.x(), off.y(), z + half.z()}, half, yaw});
      half_fp = half_fp.cwiseMax(off.cwiseAbs() + yawed_half(half.head<2>(), yaw));
      z += 2.f * half.z();
    }
    const auto c = plan_.place(half_fp, kGap, rng_, within);
    if (!c) return false;
    for (const auto& b : stack) {
      m_.add_yawed_box(b.centre + Vector3f(c->x(), c->y(), 0.f), b.half, b.yaw, pal_.crate);
    }
    return true;
  }

  bool table(const Rect& within) {
    const Vector2f half = uniform2(rng_, {0.6f, 0.35f}, {1.0f, 0.5f});
    const bool turned = rng_.chance(0.5);
    const Vector2f fp = turned ? Vector2f(half.y(), half.x()) : half;
    const auto c = plan_.place(fp, kGap, rng_, within);
    if (!c) return false;
    const float top = rng_.uniform(0.72f, 0.76f);
    m_.add_box({c->x() - fp.x(), c->y() - fp.y(), top - 0.04f},
               {c->x() + fp.x(), c->y() + fp.y(), top}, pal_.wood);
    for (int k = 0; k < 4; ++k) {
      const float sx = (k & 1) ? 1.f : -1.f, sy = (k & 2) ? 1.f : -1.f;
      const Vector2f leg = *c + Vector2f(sx * (fp.x() - 0.08f), sy * (fp.y() - 0.08f));
      m_.add_box({leg.x() - 0.03f, leg.y() - 0.03f, 0.f},
                 {leg.x() + 0.03f, leg.y() + 0.03f, top - 0.04f}, pal_.metal);
    }
    return true;
  }

  // A pot with a foliage blob; `max_radius` bounds the foliage's horizontal semi-axis.
  bool plant(const Rect& within, float max_radius) {
    const float fr = rng_.uniform(0.25f, max_radius);
    const float pot_r = rng_.uniform(0.6f, 0.9f) * std::min(fr, 0.3f);
    const float pot_h = rng_.uniform(0.3f, 0.5f);
    const float fz = rng_.uniform(0.35f, 0.8f);
    const float squash = rng_.uniform(0.85f, 1.f);
    const float half = 1.1f * fr;  // the lumps reach a tenth beyond the semi-axis
    const auto c = plan_.place({half, half}, kGap, rng_, within);
    if (!c) return false;
    m_.add_prism({c->x(), c->y(), 0.f}, {c->x(), c->y(), pot_h}, pot_r, 12, pal_.pot);
    m_.add_blob({c->x(), c->y(), pot_h + 0.8f * fz}, {fr, fr * squash, fz}, 0.3f, rng_,
                pal_.foliage, 8, 14);
    return true;
  }

  // Lamps stay out of `solid` (the L's block, partitions), where nobody would see them.
  void lamps(const Rect& area, int count, const std::vector<Rect>& solid) {
    for (int i = 0; i < count; ++i) {
      const Vector2f c =
          uniform2(rng_, area.min + Vector2f::Constant(0.5f), area.max - Vector2f::Constant(0.5f));
      const Rect fp = Rect::around(c, {0.4f, 0.4f});
      if (std::any_of(solid.begin(), solid.end(), [&](const Rect& r) { return r.near(fp, 0.1f); }))
        continue;
      if (rng_.chance(0.5)) {
        const float half = rng_.uniform(0.25f, 0.4f);
        m_.add_box({c.x() - half, c.y() - half, h_ - 0.03f}, {c.x() + half, c.y() + half, h_},
                   pal_.light);
      } else {
        // Pendant: the shade stays above the flight band (h_ >= 2.6 leaves 0.45 m of drop).
        const float bottom = std::max(kDoorTop + 0.05f, h_ - rng_.uniform(0.35f, 0.8f));
        const float r = rng_.uniform(0.15f, 0.25f);
        m_.add_prism({c.x(), c.y(), bottom + 0.18f}, {c.x(), c.y(), h_}, 0.012f, 6, pal_.metal);
        m_.add_prism({c.x(), c.y(), bottom}, {c.x(), c.y(), bottom + 0.18f}, r, 14, pal_.light);
      }
    }
  }

 private:
  MeshBuilder& m_;
  const Palette& pal_;
  float h_;
  core::Rng& rng_;
  FloorPlan& plan_;
};

}  // namespace

SceneLayout build_indoor(uint64_t seed) {
  core::Rng rng(seed);
  SceneLayout out;
  const double u = rng.uniform();
  const Kind kind = u < 0.5    ? Kind::kRoom
                    : u < 0.7  ? Kind::kCorridor
                    : u < 0.85 ? Kind::kLShape
                               : Kind::kTwoRooms;
  float w = 0.f, d = 0.f;
  switch (kind) {
    case Kind::kRoom:
      w = rng.uniform(6.f, 15.f);
      d = rng.uniform(6.f, 15.f);
      break;
    case Kind::kCorridor: {
      const float len = rng.uniform(14.f, 24.f);
      const float width = rng.uniform(2.4f, 3.6f);
      const bool along_x = rng.chance(0.5);
      w = along_x ? len : width;
      d = along_x ? width : len;
      break;
    }
    case Kind::kLShape:
      w = rng.uniform(9.f, 15.f);
      d = rng.uniform(9.f, 15.f);
      break;
    case Kind::kTwoRooms:
      w = rng.uniform(11.f, 15.f);
      d = rng.uniform(6.f, 11.f);
      break;
  }
  const float h = rng.uniform(2.6f, 3.5f);
  const Palette pal = make_palette(&out, rng);
  out.bounds = {{0.f, 0.f, 0.f}, {w, d, h}};
  out.flight_z_min = 0.8f;
  out.flight_z_max = 2.0f;

  MeshBuilder& m = out.mesh;
  m.add_box({-kSlab, -kSlab, -kSlab}, {w + kSlab, d + kSlab, 0.f}, pal.floor);
  m.add_box({-kSlab, -kSlab, h}, {w + kSlab, d + kSlab, h + kSlab}, pal.ceiling);
  m.add_box({-kSlab, -kSlab, 0.f}, {w + kSlab, 0.f, h}, pal.wall);
  m.add_box({-kSlab, d, 0.f}, {w + kSlab, d + kSlab, h}, pal.wall);
  m.add_box({-kSlab, 0.f, 0.f}, {0.f, d, h}, pal.wall);
  m.add_box({w, 0.f, 0.f}, {w + kSlab, d, h}, pal.wall);
  std::vector<WallFace> walls = {{{0.f, 0.f}, {1.f, 0.f}, {0.f, 1.f}, w},
                                 {{w, 0.f}, {0.f, 1.f}, {-1.f, 0.f}, d},
                                 {{w, d}, {-1.f, 0.f}, {0.f, -1.f}, w},
                                 {{0.f, d}, {0.f, -1.f}, {1.f, 0.f}, d}};

  const Rect area{{0.f, 0.f}, {w, d}};
  FloorPlan plan(area);
  std::vector<Rect> structure;  // inner solids that reach the ceiling
  if (kind == Kind::kLShape) {
    // The missing quarter of the L is solid, so the bounds hold no unreachable free space. It never
    // covers the centre: it is under half of each side.
    const float a = w * rng.uniform(0.3f, 0.45f);
    const float b = d * rng.uniform(0.3f, 0.45f);
    const bool right = rng.chance(0.5);
    const bool top = rng.chance(0.5);
    const Rect block{{right ? w - a : 0.f, top ? d - b : 0.f}, {right ? w : a, top ? d : b}};
    m.add_box({block.min.x(), block.min.y(), 0.f}, {block.max.x(), block.max.y(), h}, pal.wall);
    plan.take(block);
    structure.push_back(block);
    const float fx = right ? block.min.x() : block.max.x();
    const float fy = top ? block.min.y() : block.max.y();
    walls.push_back({{fx, block.min.y()}, {0.f, 1.f}, {right ? -1.f : 1.f, 0.f}, b});
    walls.push_back({{block.min.x(), fy}, {1.f, 0.f}, {0.f, top ? -1.f : 1.f}, a});
  } else if (kind == Kind::kTwoRooms) {
    const float xs = rng.chance(0.5) ? w * rng.uniform(0.36f, 0.44f)
                                     : w * rng.uniform(0.56f, 0.64f) - kPartition;
    const float dw = rng.uniform(1.0f, 1.6f);
    const float y0 = rng.uniform(0.6f, d - 0.6f - dw);
    m.add_box({xs, 0.f, 0.f}, {xs + kPartition, y0, h}, pal.wall);
    m.add_box({xs, y0 + dw, 0.f}, {xs + kPartition, d, h}, pal.wall);
    m.add_box({xs, y0, kDoorTop}, {xs + kPartition, y0 + dw, h}, pal.wall);
    plan.take({{xs, 0.f}, {xs + kPartition, y0}});
    plan.take({{xs, y0 + dw}, {xs + kPartition, d}});
    structure.push_back({{xs, 0.f}, {xs + kPartition, d}});
    plan.take({{xs - 0.9f, y0}, {xs + kPartition + 0.9f, y0 + dw}});  // keep the doorway clear
    walls.push_back({{xs, 0.f}, {0.f, 1.f}, {-1.f, 0.f}, y0});
    walls.push_back({{xs + kPartition, 0.f}, {0.f, 1.f}, {1.f, 0.f}, y0});
    walls.push_back({{xs, y0 + dw}, {0.f, 1.f}, {-1.f, 0.f}, d - y0 - dw});
    walls.push_back({{xs + kPartition, y0 + dw}, {0.f, 1.f}, {1.f, 0.f}, d - y0 - dw});
  }
  if (kind == Kind::kRoom && std::min(w, d) >= 9.f && rng.chance(0.6)) {
    // Pillars on the thirds never reach the centre, which stays free for spawning.
    const bool four = rng.chance(0.5);
    const bool round = rng.chance(0.5);
    const float r = rng.uniform(0.18f, 0.3f);
    for (int k = 0; k < (four ? 4 : 2); ++k) {
      const float px = w * ((k & 1) ? 2.f / 3.f : 1.f / 3.f);
      const float py = four ? d * ((k & 2) ? 2.f / 3.f : 1.f / 3.f) : 0.5f * d;
      if (round) {
        m.add_prism({px, py, 0.f}, {px, py, h}, r, 16, pal.pillar);
      } else {
        m.add_box({px - r, py - r, 0.f}, {px + r, py + r, h}, pal.pillar);
      }
      plan.take(Rect::around({px, py}, {r, r}));
    }
  }
  plan.take(Rect::around({0.5f * w, 0.5f * d}, {0.6f, 0.6f}));  // the spawn point

  Furnisher furnish(&m, pal, h, &rng, &plan);
  const bool corridor = kind == Kind::kCorridor;
  const float floor_area = w * d;
  auto wall = [&]() -> const WallFace& {
    return walls[static_cast<size_t>(rng.integer(0, static_cast<int>(walls.size()) - 1))];
  };
  const int shelves =
      corridor ? rng.integer(1, 3) : rng.integer(1, 2 + static_cast<int>(floor_area / 60.f));
  for (int i = 0, placed = 0; i < shelves * 3 && placed < shelves; ++i) {
    placed += furnish.shelf(wall(), corridor ? 0.4f : 0.55f);
  }
  const int doors = corridor ? rng.integer(3, 6) : rng.integer(1, 2);
  for (int i = 0, placed = 0; i < doors * 4 && placed < doors; ++i) placed += furnish.door(wall());
  if (corridor) {
    // Only along the walls: the middle lane stays open end to end.
    const int items = rng.integer(2, 5);
    for (int i = 0; i < items; ++i) {
      const WallFace& f = wall();
      const Rect band = f.rect(0.f, f.length, 0.f, 0.8f);
      if (rng.chance(0.5)) {
        furnish.plant(band, 0.34f);
      } else {
        furnish.crates(band, 0.65f);
      }
    }
  } else {
    const int crates = 1 + static_cast<int>(floor_area / rng.uniform(18.f, 30.f));
    for (int i = 0; i < crates; ++i) furnish.crates(area, 1.f);
    const int tables = static_cast<int>(floor_area / rng.uniform(30.f, 60.f));
    for (int i = 0; i < tables; ++i) furnish.table(area);
    const int plants = 1 + static_cast<int>(floor_area / rng.uniform(25.f, 45.f));
    for (int i = 0; i < plants; ++i) furnish.plant(area, 0.65f);
  }
  const int pictures = rng.integer(2, 3 + static_cast<int>(walls.size()));
  for (int i = 0; i < pictures; ++i) furnish.picture(wall());
  furnish.lamps(area, 1 + static_cast<int>(floor_area / 25.f), structure);
  return out;
}

}  // namespace skytopia::scene::procedural
