#include "engine/scene/procedural/indoor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "engine/core/rng.h"

namespace skytopia::scene::procedural {
namespace {

using Eigen::Vector2f;
using Eigen::Vector3f;

constexpr float kSlab = 0.2f;        // floor, ceiling and outer wall thickness
constexpr float kPartition = 0.15f;  // inner wall thickness
constexpr float kGap =
    0.9f;  // between obstacles: 0.2 m drone + 2 x 0.25 m planner inflation + margin
constexpr float kDoorTop = 2.1f;  // above the flight band, so doorways are navigable
constexpr float kMinRoom = 3.2f;  // no room (or corridor side) narrower than this is split off

struct Palette {
  uint16_t floor, wall, ceiling, wood, crate, pillar, pot, foliage, light, door, metal, fabric,
      screen;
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
  const std::array<Vector3f, 5> cloth = {{{0.35f, 0.38f, 0.45f},
                                          {0.55f, 0.22f, 0.2f},
                                          {0.3f, 0.45f, 0.35f},
                                          {0.6f, 0.55f, 0.45f},
                                          {0.2f, 0.2f, 0.22f}}};
  const Vector3f fabric = pick(cloth, rng);
  p.fabric = out->add_material(
      make_material(TextureKind::kConcrete, fabric, fabric * 0.7f, 0.05f, 0.15f, rng));
  const Vector3f screen = pick(cloth, rng);
  p.screen = out->add_material(
      make_material(TextureKind::kConcrete, screen, screen * 0.8f, 0.03f, 0.12f, rng));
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

  // Takes a len x depth footprint against wall `f` at a random place along it: its start along
  // the wall, or nullopt when it does not fit there.
  std::optional<float> take_against(const WallFace& f, float len, float depth) {
    if (f.length < len + 0.2f) return std::nullopt;
    const float s0 = rng_.uniform(0.1f, f.length - len - 0.1f);
    const Rect r = f.rect(s0, s0 + len, 0.f, depth);
    if (!plan_.fits(r, kGap)) return std::nullopt;
    plan_.take(r);
    return s0;
  }

  // A wardrobe, locker or fridge against the wall: a tall closed box in the band.
  bool wardrobe(const WallFace& f) {
    const float len = rng_.uniform(0.6f, 2.f);
    const float depth = rng_.uniform(0.45f, 0.65f);
    const std::optional<float> at = take_against(f, len, depth);
    if (!at) return false;
    const float s0 = *at;
    const float height = rng_.uniform(1.7f, std::min(2.3f, h_ - 0.2f));
    const uint16_t mat = rng_.chance(0.6) ? pal_.wood : pal_.metal;
    add_local_box(&m_, f, s0, s0 + len, 0.f, depth, 0.f, height, mat);
    add_local_box(&m_, f, s0 + 0.45f * len, s0 + 0.48f * len, depth, depth + 0.03f, 1.f, 1.2f,
                  pal_.metal);  // a handle: a cue for depth on a plain front
    return true;
  }

  // A sofa against the wall: seat at 0.45 m, back and arms up to 0.85 m.
  bool sofa(const WallFace& f) {
    const float len = rng_.uniform(1.6f, 2.6f);
    const float depth = rng_.uniform(0.8f, 0.95f);
    const std::optional<float> at = take_against(f, len, depth);
    if (!at) return false;
    const float s0 = *at;
    add_local_box(&m_, f, s0, s0 + len, 0.f, depth, 0.08f, 0.45f, pal_.fabric);
    add_local_box(&m_, f, s0, s0 + len, 0.f, 0.22f, 0.45f, 0.85f, pal_.fabric);
    for (float a : {s0, s0 + len - 0.18f})
      add_local_box(&m_, f, a, a + 0.18f, 0.22f, depth, 0.45f, 0.65f, pal_.fabric);
    return true;
  }

  // A free-standing screen (office partition or room divider) on two feet: a thin wall in the band
  // that hides what is behind it.
  bool partition(const Rect& within) {
    const float len = rng_.uniform(1.2f, 2.6f);
    const bool along_x = rng_.chance(0.5);
    const Vector2f half = along_x ? Vector2f(0.5f * len, 0.2f) : Vector2f(0.2f, 0.5f * len);
    const auto c = plan_.place(half, kGap, rng_, within);
    if (!c) return false;
    const float top = rng_.uniform(1.5f, 1.95f);
    const float t = 0.03f;
    const Vector2f panel = along_x ? Vector2f(0.5f * len, t) : Vector2f(t, 0.5f * len);
    const uint16_t mat = pal_.screen;
    m_.add_box({c->x() - panel.x(), c->y() - panel.y(), 0.08f},
               {c->x() + panel.x(), c->y() + panel.y(), top}, mat);
    for (float s : {-0.45f * len, 0.45f * len - 0.05f}) {
      const Vector2f p = *c + (along_x ? Vector2f(s, 0.f) : Vector2f(0.f, s));
      const Vector2f foot = along_x ? Vector2f(0.05f, 0.2f) : Vector2f(0.2f, 0.05f);
      m_.add_box({p.x() - foot.x(), p.y() - foot.y(), 0.f},
                 {p.x() + foot.x(), p.y() + foot.y(), 0.08f}, pal_.metal);
    }
    return true;
  }

  // A coat stand or floor lamp: a pole with something at head height.
  bool stand(const Rect& within) {
    const auto c = plan_.place({0.25f, 0.25f}, kGap, rng_, within);
    if (!c) return false;
    const float top = rng_.uniform(1.6f, 1.85f);
    m_.add_prism({c->x(), c->y(), 0.f}, {c->x(), c->y(), 0.03f}, 0.22f, 12, pal_.metal);
    m_.add_prism({c->x(), c->y(), 0.03f}, {c->x(), c->y(), top}, 0.02f, 6, pal_.metal);
    if (rng_.chance(0.5)) {
      m_.add_prism({c->x(), c->y(), top}, {c->x(), c->y(), top + 0.25f}, 0.2f, 14, pal_.light);
    } else {
      m_.add_blob({c->x(), c->y(), top - 0.3f}, {0.22f, 0.2f, 0.35f}, 0.3f, rng_, pal_.fabric, 6,
                  10);  // coats
    }
    return true;
  }

  // A table with chairs round it and, often, a pendant hanging low over it into the band.
  bool dining(const Rect& within) {
    const Vector2f half = uniform2(rng_, {0.55f, 0.35f}, {0.9f, 0.5f});
    const bool turned = rng_.chance(0.5);
    const Vector2f fp = turned ? Vector2f(half.y(), half.x()) : half;
    const Vector2f with_chairs = fp + Vector2f::Constant(0.45f);
    const auto c = plan_.place(with_chairs, kGap, rng_, within);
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
    // Chairs on the long sides, backs away from the table, up to 0.9..1.0 m.
    const bool long_x = fp.x() > fp.y();
    for (float side : {-1.f, 1.f}) {
      const int n = rng_.integer(1, 2);
      for (int k = 0; k < n; ++k) {
        const float along = n == 1 ? 0.f : (k == 0 ? -0.5f : 0.5f) * (long_x ? fp.x() : fp.y());
        const Vector2f at = long_x ? Vector2f(c->x() + along, c->y() + side * (fp.y() + 0.22f))
                                   : Vector2f(c->x() + side * (fp.x() + 0.22f), c->y() + along);
        chair(at, long_x ? Vector2f(0.f, side) : Vector2f(side, 0.f));
      }
    }
    if (rng_.chance(0.6) && h_ > 2.4f) {
      const float bottom = rng_.uniform(1.35f, 1.7f);
      const float r = rng_.uniform(0.18f, 0.3f);
      m_.add_prism({c->x(), c->y(), bottom + 0.2f}, {c->x(), c->y(), h_}, 0.01f, 6, pal_.metal);
      m_.add_prism({c->x(), c->y(), bottom}, {c->x(), c->y(), bottom + 0.2f}, r, 14, pal_.light);
    }
    return true;
  }

  // A chair at `at` whose back is on the side `out` points to.
  void chair(const Vector2f& at, const Vector2f& out) {
    const float s = 0.21f;
    m_.add_box({at.x() - s, at.y() - s, 0.42f}, {at.x() + s, at.y() + s, 0.46f}, pal_.wood);
    for (int k = 0; k < 4; ++k) {
      const float sx = (k & 1) ? 1.f : -1.f, sy = (k & 2) ? 1.f : -1.f;
      const Vector2f leg = at + Vector2f(sx * (s - 0.03f), sy * (s - 0.03f));
      m_.add_box({leg.x() - 0.02f, leg.y() - 0.02f, 0.f}, {leg.x() + 0.02f, leg.y() + 0.02f, 0.42f},
                 pal_.metal);
    }
    const Vector2f b = at + (s - 0.02f) * out;
    const Vector2f half = out.x() != 0.f ? Vector2f(0.02f, s) : Vector2f(s, 0.02f);
    const float back = rng_.uniform(0.88f, 1.f);
    m_.add_box({b.x() - half.x(), b.y() - half.y(), 0.46f},
               {b.x() + half.x(), b.y() + half.y(), back}, pal_.wood);
  }

  // A column from floor to ceiling.
  bool column(const Rect& within) {
    const float r = rng_.uniform(0.18f, 0.32f);
    const auto c = plan_.place({r, r}, kGap, rng_, within);
    if (!c) return false;
    if (rng_.chance(0.5)) {
      m_.add_prism({c->x(), c->y(), 0.f}, {c->x(), c->y(), h_}, r, 16, pal_.pillar);
    } else {
      m_.add_box({c->x() - r, c->y() - r, 0.f}, {c->x() + r, c->y() + r, h_}, pal_.pillar);
    }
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

// Splits the shell into rooms: each split is a wall (or the two walls of a corridor) with one
// doorway, so the rooms of every half stay joined and the free space is one region. Walls keep off
// the spawn and off the floor in front of every doorway made so far, so no later wall closes one.
class Rooms {
 public:
  Rooms(MeshBuilder* mesh, const Palette& pal, float height, core::Rng* rng, FloorPlan* plan,
        const Rect& spawn)
      : m_(*mesh), pal_(pal), h_(height), rng_(*rng), plan_(*plan), spawn_(spawn) {}

  void split(const Rect& room, int depth) {
    const bool across_x = room.size().x() >= room.size().y();  // the wall runs along y
    const float len = across_x ? room.size().x() : room.size().y();
    const bool stop = depth >= 3 || (depth >= 1 && rng_.chance(0.3));
    if (stop || len < 2.f * kMinRoom + kPartition) {
      rooms_.push_back(room);
      return;
    }
    const float lo = across_x ? room.min.x() : room.min.y();
    const bool corridor = depth == 0 && len >= 2.f * kMinRoom + 4.f && rng_.chance(0.4);
    const float cw = corridor ? rng_.uniform(1.7f, 2.3f) : 0.f;
    const float span = cw + (corridor ? 2.f : 1.f) * kPartition;
    for (int tries = 0; tries < 10; ++tries) {
      const float at = lo + kMinRoom + rng_.uniform(0.f, 1.f) * (len - 2.f * kMinRoom - span);
      const Rect band = slab(room, across_x, at, at + span);
      if (!clear_of_doorways(band)) continue;
      wall(room, across_x, at);
      Rect a = room, b = room;
      (across_x ? a.max.x() : a.max.y()) = at;
      (across_x ? b.min.x() : b.min.y()) = at + span;
      if (corridor) {
        wall(room, across_x, at + cw + kPartition);
        Rect c = room;
        (across_x ? c.min.x() : c.min.y()) = at + kPartition;
        (across_x ? c.max.x() : c.max.y()) = at + kPartition + cw;
        corridors_.push_back(c);
      }
      split(a, depth + 1);
      split(b, depth + 1);
      return;
    }
    rooms_.push_back(room);
  }

  const std::vector<Rect>& rooms() const { return rooms_; }
  const std::vector<Rect>& corridors() const { return corridors_; }
  const std::vector<Rect>& walls() const { return walls_; }

 private:
  // The strip of `room` between `a` and `b` across its long side.
  static Rect slab(const Rect& room, bool across_x, float a, float b) {
    return across_x ? Rect{{a, room.min.y()}, {b, room.max.y()}}
                    : Rect{{room.min.x(), a}, {room.max.x(), b}};
  }

  bool clear_of_doorways(const Rect& band) const {
    if (band.near(spawn_, 0.3f)) return false;
    return std::none_of(doorways_.begin(), doorways_.end(),
                        [&](const Rect& d) { return d.near(band, 1.f); });
  }

  // A partition across `room` starting at `at`, with one doorway and, often, its door open.
  void wall(const Rect& room, bool across_x, float at) {
    const float from = across_x ? room.min.y() : room.min.x();
    const float to = across_x ? room.max.y() : room.max.x();
    const float dw = rng_.uniform(1.05f, 1.4f);
    const float s = rng_.uniform(from + 0.35f, to - 0.35f - dw);
    auto box = [&](float s0, float s1, float z0, float z1) {
      const Rect q =
          across_x ? Rect{{at, s0}, {at + kPartition, s1}} : Rect{{s0, at}, {s1, at + kPartition}};
      m_.add_box({q.min.x(), q.min.y(), z0}, {q.max.x(), q.max.y(), z1}, pal_.wall);
      return q;
    };
    for (const auto& [s0, s1] : {std::pair{from, s}, std::pair{s + dw, to}}) {
      const Rect q = box(s0, s1, 0.f, h_);
      plan_.take(q);
      walls_.push_back(q);
    }
    box(s, s + dw, kDoorTop, h_);
    const bool open = rng_.chance(0.5);
    const float reach = open ? std::max(0.9f, dw + 0.15f) : 0.9f;
    const Rect clear = across_x ? Rect{{at - reach, s}, {at + kPartition + reach, s + dw}}
                                : Rect{{s, at - reach}, {s + dw, at + kPartition + reach}};
    plan_.take(clear);
    doorways_.push_back(clear);
    if (open) door_leaf(across_x, at, s, dw);
  }

  // The leaf stands at right angles to the wall at one jamb, as a door left open does; it stays
  // out of the opening, so the doorway keeps its full width.
  void door_leaf(bool across_x, float at, float s, float dw) {
    const bool far_jamb = rng_.chance(0.5);
    const bool front = rng_.chance(0.5);
    const float j = far_jamb ? s + dw + 0.005f : s - 0.045f;  // beside the opening, not in it
    const float p0 = front ? at + kPartition : at - dw;
    const float p1 = front ? at + kPartition + dw : at;
    const Vector3f lo = across_x ? Vector3f(p0, j, 0.01f) : Vector3f(j, p0, 0.01f);
    const Vector3f hi = across_x ? Vector3f(p1, j + 0.04f, 2.04f) : Vector3f(j + 0.04f, p1, 2.04f);
    m_.add_box(lo, hi, pal_.door);
  }

  MeshBuilder& m_;
  const Palette& pal_;
  float h_;
  core::Rng& rng_;
  FloorPlan& plan_;
  Rect spawn_;
  std::vector<Rect> rooms_, corridors_, walls_, doorways_;
};

std::vector<WallFace> faces(const Rect& r) {
  const Vector2f size = r.size();
  return {{r.min, {1.f, 0.f}, {0.f, 1.f}, size.x()},
          {{r.max.x(), r.min.y()}, {0.f, 1.f}, {-1.f, 0.f}, size.y()},
          {r.max, {-1.f, 0.f}, {0.f, -1.f}, size.x()},
          {{r.min.x(), r.max.y()}, {0.f, -1.f}, {1.f, 0.f}, size.y()}};
}

// Wall-side storage and seating, then free-standing furniture in the middle of the room.
void furnish_room(Furnisher* f, const Rect& room, core::Rng& rng) {
  const std::vector<WallFace> walls = faces(room);
  auto wall = [&]() -> const WallFace& { return walls[static_cast<size_t>(rng.integer(0, 3))]; };
  const float a = room.size().x() * room.size().y();
  const int storage = rng.integer(1, 2 + static_cast<int>(a / 20.f));
  for (int i = 0; i < storage; ++i) {
    if (rng.chance(0.5)) {
      f->shelf(wall(), 0.55f);
    } else {
      f->wardrobe(wall());
    }
  }
  if (rng.chance(0.5)) f->sofa(wall());
  const int pictures = rng.integer(1, 3);
  for (int i = 0; i < pictures; ++i) f->picture(wall());
  const int screens = static_cast<int>(a / rng.uniform(12.f, 22.f));
  for (int i = 0; i < screens; ++i) f->partition(room);
  const int tables = std::max(1, static_cast<int>(a / rng.uniform(14.f, 24.f)));
  for (int i = 0; i < tables; ++i) f->dining(room);
  if (a > 30.f) {
    const int columns = rng.integer(0, 2);
    for (int i = 0; i < columns; ++i) f->column(room);
  }
  const int plants = rng.integer(0, 1 + static_cast<int>(a / 20.f));
  for (int i = 0; i < plants; ++i) f->plant(room, 0.55f);
  const int crates = rng.integer(0, 1 + static_cast<int>(a / 25.f));
  for (int i = 0; i < crates; ++i) f->crates(room, 0.9f);
  const int stands = rng.integer(0, 2);
  for (int i = 0; i < stands; ++i) f->stand(room);
}

// A corridor keeps its middle lane open: only things against its walls.
void furnish_corridor(Furnisher* f, const Rect& c, core::Rng& rng) {
  const std::vector<WallFace> walls = faces(c);
  const int items = rng.integer(2, 5);
  for (int i = 0; i < items; ++i) {
    const WallFace& w = walls[static_cast<size_t>(rng.integer(0, 3))];
    const Rect band = w.rect(0.f, w.length, 0.f, 0.7f);
    const double u = rng.uniform();
    if (u < 0.3) {
      f->plant(band, 0.32f);
    } else if (u < 0.6) {
      f->shelf(w, 0.4f);
    } else if (u < 0.8) {
      f->stand(band);
    } else {
      f->picture(w);
    }
  }
}

}  // namespace

SceneLayout build_indoor(uint64_t seed) {
  core::Rng rng(seed);
  SceneLayout out;
  // A flat or an office floor: large enough for three to six rooms.
  const float w = rng.uniform(10.f, 18.f);
  const float d = rng.uniform(8.f, 14.f);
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

  const Rect area{{0.f, 0.f}, {w, d}};
  FloorPlan plan(area);
  const Rect spawn = Rect::around({0.5f * w, 0.5f * d}, {0.6f, 0.6f});
  plan.take(spawn);
  Rooms rooms(&m, pal, h, &rng, &plan, spawn);
  rooms.split(area, 0);

  Furnisher furnish(&m, pal, h, &rng, &plan);
  // Closed doors on the outer walls lead nowhere, but rooms have them.
  const std::vector<WallFace> shell = faces(area);
  const int doors = rng.integer(1, 3);
  for (int i = 0, placed = 0; i < doors * 4 && placed < doors; ++i) {
    placed += furnish.door(shell[static_cast<size_t>(rng.integer(0, 3))]);
  }
  for (const Rect& c : rooms.corridors()) furnish_corridor(&furnish, c, rng);
  for (const Rect& r : rooms.rooms()) furnish_room(&furnish, r, rng);
  furnish.lamps(area, 1 + static_cast<int>(w * d / 20.f), rooms.walls());
  return out;
}

}  // namespace skytopia::scene::procedural
