#include "engine/scene/procedural/urban.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "engine/core/rng.h"

namespace skytopia::scene::procedural {
namespace {

using Eigen::Vector2f;
using Eigen::Vector3f;

constexpr float kGap = 1.0f;     // between street furniture: wide enough to fly through at speed
constexpr float kKerb = 0.12f;   // pavement height above the road
constexpr float kDepth = 8.f;    // building depth behind the facade line
constexpr float kGround = 0.3f;  // ground slab thickness

struct Palette {
  uint16_t asphalt, pavement, marking, kerb_stone, metal, glass, tyre, wood, stone, water, soil,
      bark, leaves, sign;
  std::array<uint16_t, 5> paint;
  std::vector<uint16_t> facades;  // one per facade style drawn for this scene
};

Palette make_palette(SceneLayout* out, core::Rng& rng) {
  Palette p;
  const Vector3f dark(0.2f, 0.2f, 0.2f);
  p.asphalt = out->add_material(make_material(TextureKind::kAsphalt, {0.22f, 0.22f, 0.23f},
                                              {0.5f, 0.5f, 0.48f}, 0.03f, 0.35f, rng));
  const std::array<Vector3f, 3> paving = {
      {{0.62f, 0.6f, 0.56f}, {0.55f, 0.45f, 0.38f}, {0.7f, 0.68f, 0.62f}}};
  const Vector3f paving_colour = pick(paving, rng);
  const float slab = rng.uniform(0.35f, 0.7f);
  p.pavement = out->add_material(
      make_material(TextureKind::kPavement, paving_colour, {0.35f, 0.34f, 0.32f}, slab, 0.2f, rng));
  p.marking = out->add_material(
      make_material(TextureKind::kPlain, {0.92f, 0.92f, 0.88f}, dark, 0.5f, 0.05f, rng));
  p.kerb_stone = out->add_material(
      make_material(TextureKind::kConcrete, {0.6f, 0.6f, 0.58f}, dark, 0.3f, 0.2f, rng));
  p.metal = out->add_material(
      make_material(TextureKind::kPlain, {0.3f, 0.32f, 0.33f}, dark, 0.5f, 0.06f, rng));
  p.glass = out->add_material(
      make_material(TextureKind::kPlain, {0.16f, 0.2f, 0.24f}, dark, 0.5f, 0.08f, rng));
  p.tyre = out->add_material(
      make_material(TextureKind::kPlain, {0.07f, 0.07f, 0.07f}, dark, 0.5f, 0.05f, rng));
  p.wood = out->add_material(make_material(TextureKind::kPlanks, {0.55f, 0.38f, 0.22f},
                                           {0.25f, 0.18f, 0.12f}, 0.1f, 0.3f, rng));
  p.stone = out->add_material(
      make_material(TextureKind::kConcrete, {0.7f, 0.68f, 0.64f}, dark, 0.4f, 0.2f, rng));
  p.water = out->add_material(make_material(TextureKind::kConcrete, {0.25f, 0.42f, 0.52f},
                                            {0.6f, 0.7f, 0.8f}, 0.6f, 0.25f, rng));
  p.soil = out->add_material(make_material(TextureKind::kSoil, {0.35f, 0.26f, 0.18f},
                                           {0.5f, 0.45f, 0.4f}, 0.1f, 0.3f, rng));
  p.bark = out->add_material(make_material(TextureKind::kBark, {0.42f, 0.34f, 0.26f},
                                           {0.2f, 0.15f, 0.1f}, 0.2f, 0.2f, rng));
  p.leaves = out->add_material(make_material(TextureKind::kFoliage, {0.22f, 0.4f, 0.14f},
                                             {0.4f, 0.55f, 0.2f}, 0.12f, 0.4f, rng));
  p.sign = out->add_material(
      make_material(TextureKind::kPlain, {0.15f, 0.3f, 0.7f}, dark, 0.5f, 0.04f, rng));
  const std::array<Vector3f, 7> car = {{{0.7f, 0.1f, 0.1f},
                                        {0.1f, 0.2f, 0.55f},
                                        {0.7f, 0.7f, 0.72f},
                                        {0.08f, 0.08f, 0.1f},
                                        {0.9f, 0.9f, 0.88f},
                                        {0.15f, 0.4f, 0.2f},
                                        {0.85f, 0.7f, 0.15f}}};
  for (auto& c : p.paint) {
    const Vector3f colour = pick(car, rng);
    c = out->add_material(make_material(TextureKind::kPlain, colour, dark, 0.5f, 0.04f, rng));
  }
  // Facade styles: windowed walls in several colours, brick, concrete and plain (weak) render.
  const std::array<Vector3f, 6> render = {{{0.82f, 0.78f, 0.68f},
                                           {0.75f, 0.72f, 0.7f},
                                           {0.66f, 0.52f, 0.42f},
                                           {0.85f, 0.84f, 0.8f},
                                           {0.6f, 0.62f, 0.64f},
                                           {0.78f, 0.66f, 0.5f}}};
  const int styles = rng.integer(4, 7);
  for (int i = 0; i < styles; ++i) {
    const double u = rng.uniform();
    const Vector3f colour = pick(render, rng);
    const float storey = rng.uniform(3.1f, 3.6f);
    Material m;
    if (u < 0.45) {
      m = make_material(TextureKind::kFacade, colour, {0.2f, 0.26f, 0.32f}, storey, 0.12f, rng);
    } else if (u < 0.65) {
      m = make_material(TextureKind::kBrick, {0.55f, 0.27f, 0.19f}, {0.72f, 0.7f, 0.66f},
                        rng.uniform(0.5f, 0.9f), 0.25f, rng);  // blocks the Gaussians resolve
    } else if (u < 0.85) {
      m = make_material(TextureKind::kConcrete, colour * 0.85f, dark, 1.5f, 0.2f, rng);
    } else {
      m = make_material(TextureKind::kPlain, colour, colour, 4.f, 0.03f, rng);
    }
    p.facades.push_back(out->add_material(m));
  }
  return p;
}

// A building row runs along `along` from `origin`, its facades facing `inward` (into the street),
// its bodies extending kDepth behind.
struct Row {
  Vector2f origin, along, inward;
  float length;
};

class Street {
 public:
  Street(MeshBuilder* mesh, const Palette& pal, core::Rng* rng, FloorPlan* plan)
      : m_(*mesh), pal_(pal), rng_(*rng), plan_(*plan) {}

  // Returns the tallest roof.
  float buildings(const Row& row, float min_h, float max_h) {
    float top = 0.f;
    for (float s = 0.f; s < row.length - 0.01f;) {
      float width = rng_.uniform(6.f, 16.f);
      if (row.length - (s + width) < 4.f) width = row.length - s;  // no sliver at the end
      const float height = rng_.uniform(min_h, max_h);
      const uint16_t facade = pal_.facades[static_cast<size_t>(
          rng_.integer(0, static_cast<int>(pal_.facades.size()) - 1))];
      box(row, s, s + width, -kDepth, 0.f, 0.f, height, facade);
      top = std::max(top, height);
      if (rng_.chance(0.3)) awning(row, s, width);
      if (rng_.chance(0.35)) balconies(row, s, width, height);
      s += width;
    }
    return top;
  }

  // Parked cars along a kerb line: slots along y at x = `x`, facing +-y.
  void parked_cars(float x, float y0, float y1) {
    for (float y = y0 + rng_.uniform(0.f, 4.f); y < y1;) {
      const bool van = rng_.chance(0.25);
      const float len = van ? rng_.uniform(4.8f, 5.5f) : rng_.uniform(3.8f, 4.8f);
      if (y + len > y1) break;
      if (rng_.chance(0.95)) {
        const float wiggle = rng_.uniform(-0.04f, 0.04f);
        const float heading = rng_.chance(0.5) ? 1.5707963f : -1.5707963f;
        car({x, y + 0.5f * len}, heading + wiggle, len, van);
      }
      y += len + rng_.uniform(1.0f, 2.5f);
    }
  }

  // A vehicle's body frame (x forward along `yaw`, origin on the ground at `c`) once its
  // len x wid footprint is taken from the floor plan; nullopt when it does not fit.
  struct Body {
    Eigen::Matrix3f r;
    Vector3f o;
    Vector3f at(float fx, float fy, float z) const { return o + r * Vector3f(fx, fy, z); }
  };
  std::optional<Body> take_body(const Vector2f& c, float yaw, float len, float wid) {
    const Rect fp = Rect::around(c, yawed_half({0.5f * len, 0.5f * wid}, yaw));
    if (!plan_.fits(fp, kGap)) return std::nullopt;
    plan_.take(fp);
    return Body{Eigen::AngleAxisf(yaw, Vector3f::UnitZ()).toRotationMatrix(), {c.x(), c.y(), 0.f}};
  }

  // A car or van centred at `c`, heading `yaw` (0 = +x); skipped when it does not fit.
  bool car(const Vector2f& c, float yaw, float len, bool van) {
    const float wid = van ? rng_.uniform(1.9f, 2.05f) : rng_.uniform(1.7f, 1.9f);
    const std::optional<Body> body_frame = take_body(c, yaw, len, wid);
    if (!body_frame) return false;
    const Eigen::Matrix3f& r = body_frame->r;
    auto at = [&](float fx, float fy, float z) { return body_frame->at(fx, fy, z); };
    const uint16_t paint = pal_.paint[static_cast<size_t>(rng_.integer(0, 4))];
    const float clearance = 0.28f, wheel = 0.31f;
    if (van) {
      const float body = rng_.uniform(1.6f, 2.0f);
      m_.add_oriented_box(at(-0.1f * len, 0.f, clearance + 0.5f * body),
                          {0.4f * len, 0.5f * wid, 0.5f * body}, r, paint);
      m_.add_oriented_box(at(0.38f * len, 0.f, clearance + 0.45f * body),
                          {0.12f * len, 0.48f * wid, 0.45f * body}, r, pal_.glass);
    } else {
      const float body = rng_.uniform(0.6f, 0.75f), cabin = rng_.uniform(0.5f, 0.7f);
      m_.add_oriented_box(at(0.f, 0.f, clearance + 0.5f * body),
                          {0.5f * len, 0.5f * wid, 0.5f * body}, r, paint);
      m_.add_oriented_box(at(-0.05f * len, 0.f, clearance + body + 0.5f * cabin),
                          {0.27f * len, 0.45f * wid, 0.5f * cabin}, r, pal_.glass);
    }
    for (int k = 0; k < 4; ++k) {
      const float fx = (k & 1) ? 0.33f * len : -0.33f * len;
      const float side = (k & 2) ? 1.f : -1.f;
      m_.add_prism(at(fx, side * (0.5f * wid - 0.25f), wheel),
                   at(fx, side * (0.5f * wid + 0.01f), wheel), wheel, 12, pal_.tyre);
    }
    return true;
  }

  // A lamp post at `c` whose arm reaches towards `arm` (unit, horizontal).
  bool lamp_post(const Vector2f& c, const Vector2f& arm) {
    const Rect fp = Rect::around(c, {0.12f, 0.12f});
    if (!plan_.fits(fp, kGap)) return false;
    plan_.take(fp);
    const float h = rng_.uniform(5.f, 7.f);
    m_.add_prism({c.x(), c.y(), 0.f}, {c.x(), c.y(), 0.5f}, 0.12f, 10, pal_.metal);
    m_.add_prism({c.x(), c.y(), 0.f}, {c.x(), c.y(), h}, 0.07f, 10, pal_.metal);
    const Vector2f tip = c + 1.3f * arm;
    const Vector2f lo = c.cwiseMin(tip) - Vector2f::Constant(0.04f);
    const Vector2f hi = c.cwiseMax(tip) + Vector2f::Constant(0.04f);
    m_.add_box({lo.x(), lo.y(), h - 0.08f}, {hi.x(), hi.y(), h}, pal_.metal);
    m_.add_box({tip.x() - 0.25f, tip.y() - 0.15f, h - 0.2f},
               {tip.x() + 0.25f, tip.y() + 0.15f, h - 0.05f}, pal_.marking);
    return true;
  }

  // A street tree: a short trunk and a canopy kept above the flight band, at most `max_r` wide.
  // `reserve` claims the footprint (false when the caller already has, e.g. for a planter).
  // `crown_base` is the height of the crown's underside above z0: park trees start theirs at
  // 1..2 m, in the band (the caller then reserves the crown's footprint).
  bool tree(const Vector2f& c, float z0, bool pit, float max_r, bool reserve = true,
            float crown_base = 3.25f) {
    const float rxy = std::min(max_r, rng_.uniform(1.4f, 2.3f));
    // A crown low enough to reach into the band claims its own footprint.
    const float half = crown_base < 2.2f ? 1.1f * rxy : 0.25f;
    const Rect fp = Rect::around(c, {half, half});
    if (reserve) {
      if (!plan_.fits(fp, kGap)) return false;
      plan_.take(fp);
    }
    if (pit)
      m_.add_box({c.x() - 0.6f, c.y() - 0.6f, z0 - 0.1f}, {c.x() + 0.6f, c.y() + 0.6f, z0 + 0.02f},
                 pal_.soil);
    TrunkShape t;
    t.base = {c.x(), c.y(), z0 - 0.05f};
    t.length = rng_.uniform(4.f, 5.5f);
    t.radius_base = rng_.uniform(0.11f, 0.18f);
    t.radius_top = 0.6f * t.radius_base;
    t.wobble = 0.03f;
    t.rings = 6;
    m_.add_trunk(t, rng_, pal_.bark);
    const float rz = rng_.uniform(1.2f, 1.8f);
    const float squash = rng_.uniform(0.85f, 1.f);
    const float cz = z0 + crown_base + 1.15f * rz;  // lumps reach 0.1 rz below the ellipsoid
    m_.add_blob({c.x(), c.y(), cz}, {rxy, rxy * squash, rz}, 0.3f, rng_, pal_.leaves, 9, 16);
    return true;
  }

  // A bench along y (or x), its backrest on a random long side.
  bool bench(const Rect& within, bool along_y, float z0) {
    const float len = rng_.uniform(1.5f, 2.f);
    const Vector2f half = along_y ? Vector2f(0.3f, 0.5f * len) : Vector2f(0.5f * len, 0.3f);
    const auto c = plan_.place(half, kGap, rng_, within);
    if (!c) return false;
    const Vector2f lo = *c - half, hi = *c + half;
    m_.add_box({lo.x(), lo.y(), z0 + 0.4f}, {hi.x(), hi.y(), z0 + 0.46f}, pal_.wood);
    const bool back_low = rng_.chance(0.5);
    if (along_y) {
      const float bx = back_low ? lo.x() : hi.x() - 0.06f;
      m_.add_box({bx, lo.y(), z0 + 0.5f}, {bx + 0.06f, hi.y(), z0 + 0.9f}, pal_.wood);
      for (float y : {lo.y() + 0.15f, hi.y() - 0.2f})
        m_.add_box({lo.x() + 0.05f, y, z0}, {hi.x() - 0.05f, y + 0.05f, z0 + 0.5f}, pal_.metal);
    } else {
      const float by = back_low ? lo.y() : hi.y() - 0.06f;
      m_.add_box({lo.x(), by, z0 + 0.5f}, {hi.x(), by + 0.06f, z0 + 0.9f}, pal_.wood);
      for (float x : {lo.x() + 0.15f, hi.x() - 0.2f})
        m_.add_box({x, lo.y() + 0.05f, z0}, {x + 0.05f, hi.y() - 0.05f, z0 + 0.5f}, pal_.metal);
    }
    return true;
  }

  bool bin(const Rect& within, float z0) {
    const float r = rng_.uniform(0.22f, 0.3f);
    const auto c = plan_.place({r, r}, kGap, rng_, within);
    if (!c) return false;
    const float h = rng_.uniform(0.85f, 1.f);
    const uint16_t paint = pal_.paint[static_cast<size_t>(rng_.integer(0, 4))];
    m_.add_prism({c->x(), c->y(), z0}, {c->x(), c->y(), z0 + h}, r, 12, paint);
    return true;
  }

  bool sign(const Rect& within, float z0) {
    const auto c = plan_.place({0.35f, 0.35f}, kGap, rng_, within);
    if (!c) return false;
    const float h = rng_.uniform(2.4f, 2.9f);
    m_.add_prism({c->x(), c->y(), z0}, {c->x(), c->y(), z0 + h}, 0.04f, 8, pal_.metal);
    m_.add_yawed_box({c->x(), c->y() + 0.05f, z0 + h - 0.3f}, {0.3f, 0.02f, 0.3f},
                     rng_.uniform(-0.3f, 0.3f), pal_.sign);
    return true;
  }

  // A low planter box with a shrub that reaches into the flight band.
  bool planter(const Rect& within, float z0) {
    const bool along_y = rng_.chance(0.7);
    const float l = rng_.uniform(1.f, 2.f), t = rng_.uniform(0.5f, 0.8f);
    const Vector2f half = along_y ? Vector2f(0.5f * t, 0.5f * l) : Vector2f(0.5f * l, 0.5f * t);
    const auto c = plan_.place(half + Vector2f::Constant(0.1f), kGap, rng_, within);
    if (!c) return false;
    const float h = rng_.uniform(0.4f, 0.6f);
    m_.add_box({c->x() - half.x(), c->y() - half.y(), z0},
               {c->x() + half.x(), c->y() + half.y(), z0 + h}, pal_.stone);
    const float rz = rng_.uniform(0.4f, 0.7f);
    m_.add_blob({c->x(), c->y(), z0 + h + 0.5f * rz}, {half.x() * 0.9f, half.y() * 0.9f, rz}, 0.25f,
                rng_, pal_.leaves, 7, 12);
    return true;
  }

  // A cafe table under a parasol, with chairs: the canopy is an overhang in the flight band.
  bool cafe_table(const Rect& within, float z0) {
    const float canopy = rng_.uniform(1.f, 1.4f);
    const auto c = plan_.place({canopy, canopy}, kGap, rng_, within);
    if (!c) return false;
    const float top = z0 + 0.74f;
    m_.add_prism({c->x(), c->y(), top - 0.03f}, {c->x(), c->y(), top}, 0.4f, 16, pal_.metal);
    m_.add_prism({c->x(), c->y(), z0}, {c->x(), c->y(), top - 0.03f}, 0.04f, 8, pal_.metal);
    const float h = rng_.uniform(2.25f, 2.45f);
    m_.add_prism({c->x(), c->y(), top}, {c->x(), c->y(), h}, 0.025f, 6, pal_.metal);
    const uint16_t cloth = pal_.paint[static_cast<size_t>(rng_.integer(0, 4))];
    m_.add_prism({c->x(), c->y(), h}, {c->x(), c->y(), h + 0.08f}, canopy, 12, cloth);
    const int chairs = rng_.integer(2, 4);
    for (int k = 0; k < chairs; ++k) {
      const float a = 1.5707963f * static_cast<float>(k) + rng_.uniform(-0.3f, 0.3f);
      const Vector2f s = *c + 0.7f * Vector2f(std::cos(a), std::sin(a));
      m_.add_yawed_box({s.x(), s.y(), z0 + 0.23f}, {0.2f, 0.2f, 0.23f}, a, pal_.wood);
    }
    return true;
  }

  // A bus shelter against the facade line of the pavement [x0, x0 + 1.5].
  bool shelter(float x0, float facing, float len, float z0) {
    const float y = rng_.uniform(3.f, len - 7.f);
    const Rect fp{{std::min(x0, x0 + facing * 1.5f), y},
                  {std::max(x0, x0 + facing * 1.5f), y + 3.6f}};
    if (!plan_.fits(fp, kGap)) return false;
    plan_.take(fp);
    const float back = facing > 0.f ? fp.min.x() : fp.max.x() - 0.05f;
    m_.add_box({back, y, z0 + 0.1f}, {back + 0.05f, y + 3.6f, z0 + 2.3f}, pal_.glass);
    m_.add_box({fp.min.x(), y, z0 + 0.1f}, {fp.max.x(), y + 0.05f, z0 + 2.3f}, pal_.glass);
    m_.add_box({fp.min.x(), y + 3.55f, z0 + 0.1f}, {fp.max.x(), y + 3.6f, z0 + 2.3f}, pal_.glass);
    m_.add_box({fp.min.x(), y, z0 + 2.3f}, {fp.max.x(), y + 3.6f, z0 + 2.42f}, pal_.metal);
    for (float py : {y + 0.05f, y + 3.5f}) {
      for (float px : {fp.min.x(), fp.max.x() - 0.05f})
        m_.add_box({px, py, z0}, {px + 0.05f, py + 0.05f, z0 + 2.3f}, pal_.metal);
    }
    const float seat = facing > 0.f ? fp.min.x() + 0.05f : fp.max.x() - 0.45f;
    m_.add_box({seat, y + 0.6f, z0 + 0.42f}, {seat + 0.4f, y + 3.f, z0 + 0.47f}, pal_.wood);
    return true;
  }

  // A building standing forward of the row, or filling a corner: its corners hide what is behind.
  float block(const Rect& r, float min_h, float max_h) {
    const float height = rng_.uniform(min_h, max_h);
    const uint16_t facade = pal_.facades[static_cast<size_t>(
        rng_.integer(0, static_cast<int>(pal_.facades.size()) - 1))];
    m_.add_box({r.min.x(), r.min.y(), 0.f}, {r.max.x(), r.max.y(), height}, facade);
    plan_.take(r);
    return height;
  }

  // A yard wall across the street at `y` with a gated arch between x0 and x1: the lintel stays
  // above the flight band.
  void gate_wall(float y, float x0, float x1, float w) {
    const float h = rng_.uniform(2.8f, 3.6f), t = 0.4f;
    const uint16_t mat = rng_.chance(0.5) ? pal_.stone : pal_.facades.front();
    for (const auto& [a, b] : {std::pair{0.f, x0}, std::pair{x1, w}}) {
      if (b - a < 0.05f) continue;
      m_.add_box({a, y, 0.f}, {b, y + t, h}, mat);
      plan_.take({{a, y}, {b, y + t}});
    }
    m_.add_box({x0, y, 2.5f}, {x1, y + t, h}, mat);
    for (float x : {x0 - 0.15f, x1 - 0.15f})
      m_.add_box({x, y - 0.1f, 0.f}, {x + 0.3f, y + t + 0.1f, h + 0.2f}, pal_.stone);  // piers
    plan_.take({{x0 - 0.2f, y - 1.2f}, {x1 + 0.2f, y + t + 1.2f}});  // the gateway stays open
  }

  // A lorry parked or stopped in a lane: a cab and a tall box body, heading +-y.
  bool truck(const Vector2f& c, float yaw) {
    const float len = rng_.uniform(6.5f, 9.f), wid = rng_.uniform(2.3f, 2.5f);
    const std::optional<Body> body_frame = take_body(c, yaw, len, wid);
    if (!body_frame) return false;
    const Eigen::Matrix3f& r = body_frame->r;
    auto at = [&](float fx, float fy, float z) { return body_frame->at(fx, fy, z); };
    const float body = rng_.uniform(2.6f, 3.3f), cab = 0.2f * len;
    const uint16_t paint = pal_.paint[static_cast<size_t>(rng_.integer(0, 4))];
    m_.add_oriented_box(at(-0.5f * cab, 0.f, 0.5f + 0.5f * body),
                        {0.5f * (len - cab) - 0.05f, 0.5f * wid, 0.5f * body}, r, pal_.marking);
    m_.add_oriented_box(at(0.5f * len - 0.5f * cab, 0.f, 1.5f), {0.5f * cab, 0.48f * wid, 1.1f}, r,
                        paint);
    for (float fx : {-0.35f * len, 0.f, 0.38f * len}) {
      for (float side : {-1.f, 1.f}) {
        m_.add_prism(at(fx, side * (0.5f * wid - 0.3f), 0.45f),
                     at(fx, side * (0.5f * wid + 0.01f), 0.45f), 0.45f, 12, pal_.tyre);
      }
    }
    return true;
  }

  // Road works: a fenced pit in a lane, 2 m mesh panels on feet the drone cannot see through
  // well, a striped barrier at the front.
  bool roadworks(const Rect& within) {
    const Vector2f half = uniform2(rng_, {1.f, 1.8f}, {1.4f, 3.f});
    const auto c = plan_.place(half, kGap, rng_, within);
    if (!c) return false;
    const Vector2f lo = *c - half, hi = *c + half;
    const float t = 0.04f, top = 2.f;
    m_.add_box({lo.x(), lo.y(), 0.f}, {lo.x() + t, hi.y(), top}, pal_.metal);
    m_.add_box({hi.x() - t, lo.y(), 0.f}, {hi.x(), hi.y(), top}, pal_.metal);
    m_.add_box({lo.x() + t, lo.y(), 0.f}, {hi.x() - t, lo.y() + t, top}, pal_.metal);
    m_.add_box({lo.x() + t, hi.y() - t, 0.f}, {hi.x() - t, hi.y(), top}, pal_.metal);
    // The spoil heap fills the pen up to the fence, so no pocket of free space is fenced in.
    m_.add_box({lo.x() + 0.03f, lo.y() + 0.03f, 0.f}, {hi.x() - 0.03f, hi.y() - 0.03f, 1.1f},
               pal_.soil);
    const uint16_t stripe = pal_.paint[static_cast<size_t>(rng_.integer(0, 4))];
    m_.add_box({lo.x(), lo.y() - 0.12f, 0.9f}, {hi.x(), lo.y() - 0.05f, 1.15f}, stripe);
    return true;
  }

  // A kiosk or market stall: a closed hut with an awning, 2.4..2.8 m tall.
  bool kiosk(const Rect& within, float z0) {
    const Vector2f half = uniform2(rng_, {0.8f, 0.8f}, {1.3f, 1.5f});
    const auto c = plan_.place(half + Vector2f::Constant(0.3f), kGap, rng_, within);
    if (!c) return false;
    const float h = rng_.uniform(2.3f, 2.6f);
    m_.add_box({c->x() - half.x(), c->y() - half.y(), z0},
               {c->x() + half.x(), c->y() + half.y(), z0 + h},
               pal_.facades[static_cast<size_t>(
                   rng_.integer(0, static_cast<int>(pal_.facades.size()) - 1))]);
    const uint16_t roof = pal_.paint[static_cast<size_t>(rng_.integer(0, 4))];
    m_.add_box({c->x() - half.x() - 0.3f, c->y() - half.y() - 0.3f, z0 + h},
               {c->x() + half.x() + 0.3f, c->y() + half.y() + 0.3f, z0 + h + 0.15f}, roof);
    return true;
  }

  // Scaffolding on a facade stretch: standards every ~2 m in two lines with a deck above the band;
  // the drone can thread between the poles.
  void scaffolding(float x_facade, float inward, float y0, float len, float z0) {
    const float depth = 1.2f;
    const Rect fp{{std::min(x_facade, x_facade + inward * depth), y0},
                  {std::max(x_facade, x_facade + inward * depth), y0 + len}};
    if (!plan_.fits(fp, kGap)) return;
    plan_.take(fp);
    const float deck = rng_.uniform(2.2f, 2.5f);
    for (float y = y0 + 0.05f; y < y0 + len; y += rng_.uniform(1.8f, 2.2f)) {
      for (float d : {0.15f, depth - 0.05f}) {
        const float x = x_facade + inward * d;
        m_.add_prism({x, y, z0}, {x, y, z0 + deck + 1.f}, 0.025f, 6, pal_.metal);
      }
    }
    m_.add_box({fp.min.x(), y0, z0 + deck}, {fp.max.x(), y0 + len, z0 + deck + 0.05f}, pal_.wood);
    m_.add_box({fp.min.x(), y0, z0 + deck + 0.9f}, {fp.max.x(), y0 + len, z0 + deck + 0.95f},
               pal_.wood);
  }

  // Bollards in a line from `a` towards `b`, 1.6 m apart.
  void bollards(const Vector2f& a, const Vector2f& b, float z0) {
    const float len = (b - a).norm();
    for (float s = 0.f; s <= len; s += 1.6f) {
      const Vector2f c = a + (len > 0.f ? s / len : 0.f) * (b - a);
      const Rect fp = Rect::around(c, {0.1f, 0.1f});
      if (!plan_.fits(fp, 0.5f)) continue;
      plan_.take(fp);
      m_.add_prism({c.x(), c.y(), z0}, {c.x(), c.y(), z0 + 0.9f}, 0.09f, 10, pal_.metal);
    }
  }

 private:
  void box(const Row& row, float s0, float s1, float p0, float p1, float z0, float z1,
           uint16_t mat) {
    const Vector2f a = row.origin + s0 * row.along + p0 * row.inward;
    const Vector2f b = row.origin + s1 * row.along + p1 * row.inward;
    const Vector2f lo = a.cwiseMin(b), hi = a.cwiseMax(b);
    m_.add_box({lo.x(), lo.y(), z0}, {hi.x(), hi.y(), z1}, mat);
  }

  // A shop awning over the pavement: an overhang inside the flight band.
  void awning(const Row& row, float s, float width) {
    const float w = std::min(width - 1.f, rng_.uniform(3.f, 6.f));
    if (w < 2.f) return;
    const float s0 = s + rng_.uniform(0.5f, width - w - 0.5f + 1e-3f);
    const float depth = rng_.uniform(1.f, 1.6f);
    const float z = rng_.uniform(2.55f, 2.8f);
    const uint16_t paint = pal_.paint[static_cast<size_t>(rng_.integer(0, 4))];
    box(row, s0, s0 + w, 0.f, depth, z, z + 0.12f, paint);
    // Nothing may stand under it: lamp posts and trees would pierce it.
    const Vector2f a = row.origin + s0 * row.along,
                   b = row.origin + (s0 + w) * row.along + depth * row.inward;
    plan_.take({a.cwiseMin(b), a.cwiseMax(b)});
  }

  // Balconies from the first floor up: above the flight band (storeys are >= 3.1 m).
  void balconies(const Row& row, float s, float width, float height) {
    const float storey = 3.3f, bay = rng_.uniform(2.5f, 3.5f);
    const float depth = rng_.uniform(0.9f, 1.3f);
    for (float z = storey; z + 1.5f < height; z += storey) {
      for (float b = s + 0.6f; b + bay < s + width - 0.6f; b += bay + rng_.uniform(1.f, 2.f)) {
        box(row, b, b + bay, 0.f, depth, z, z + 0.15f, pal_.stone);
        box(row, b, b + bay, depth - 0.05f, depth, z + 0.15f, z + 1.05f, pal_.metal);
      }
    }
  }

  MeshBuilder& m_;
  const Palette& pal_;
  core::Rng& rng_;
  FloorPlan& plan_;
};

// A central reservation: a raised strip with trees whose crowns hang into the band, lamp posts
// and signs, broken at the crossings the plan already holds.
void median(MeshBuilder* m, Street* street, FloorPlan* plan, const Palette& pal, float w, float len,
            core::Rng& rng) {
  const float half = 0.5f * rng.uniform(1.2f, 1.8f);
  const float cx = 0.5f * w;
  for (float y = rng.uniform(3.f, 6.f); y < len - 4.f;) {
    const float l = rng.uniform(6.f, 12.f);
    const Rect strip{{cx - half, y}, {cx + half, std::min(y + l, len - 3.f)}};
    y += l + rng.uniform(4.f, 7.f);  // gaps to cross at
    const float crown = rng.uniform(1.f, 1.6f);
    const Vector2f c(cx, 0.5f * (strip.min.y() + strip.max.y()));
    const Rect canopy = Rect::around(c, Vector2f::Constant(1.1f * crown));
    if (!plan->fits(strip, 1.f) || !plan->fits(canopy, 1.f)) continue;
    // The lamp post claims its own footprint first; the strip and canopy are claimed after.
    if (rng.chance(0.7)) {
      street->tree(c, kKerb, false, crown, false, rng.uniform(1.f, 1.8f));
    } else {
      street->lamp_post(c, {rng.chance(0.5) ? 1.f : -1.f, 0.f});
    }
    plan->take(strip);
    plan->take(canopy);
    m->add_box({strip.min.x(), strip.min.y(), -kGround}, {strip.max.x(), strip.max.y(), kKerb},
               pal.kerb_stone);
  }
}

// Road, kerbs, markings, cars and pavement furniture of a street `w` wide and `len` long.
void furnish_street(MeshBuilder* m, Street* street, FloorPlan* plan, const Palette& pal, float w,
                    float len, core::Rng& rng) {
  float sw = rng.uniform(2.5f, 4.5f);
  sw = std::min(sw, 0.5f * (w - 7.f));  // at least two 3.5 m lanes
  m->add_box({sw, 0.f, -kGround}, {w - sw, len, 0.f}, pal.asphalt);
  m->add_box({0.f, 0.f, -kGround}, {sw, len, kKerb}, pal.pavement);
  m->add_box({w - sw, 0.f, -kGround}, {w, len, kKerb}, pal.pavement);
  // Kerb stones stand 5 mm proud of the pavement so that the two tops never coincide.
  m->add_box({sw - 0.15f, 0.f, -kGround}, {sw, len, kKerb + 0.005f}, pal.kerb_stone);
  m->add_box({w - sw, 0.f, -kGround}, {w - sw + 0.15f, len, kKerb + 0.005f}, pal.kerb_stone);

  const float mark = 0.01f;
  for (float y = rng.uniform(0.f, 3.f); y + 3.f < len; y += 6.f)
    m->add_box({0.5f * w - 0.06f, y, 0.f}, {0.5f * w + 0.06f, y + 3.f, mark}, pal.marking);
  for (float x : {sw + 0.25f, w - sw - 0.35f})
    m->add_box({x, 0.f, 0.f}, {x + 0.1f, len, mark}, pal.marking);
  const int crossings = rng.integer(1, 2);
  for (int i = 0; i < crossings; ++i) {
    const float y0 = i == 0 ? rng.uniform(5.f, 12.f) : len - rng.uniform(8.f, 15.f);
    for (float x = sw + 0.5f; x + 0.5f < w - sw - 0.5f; x += 1.f)
      m->add_box({x, y0, 0.f}, {x + 0.5f, y0 + 3.f, mark + 0.002f}, pal.marking);
    plan->take({{sw, y0 - 1.f}, {w - sw, y0 + 4.f}});  // nobody parks on a crossing
  }

  // Each kerb has parked cars, or else young trees whose crowns start 1.2..2 m up and overhang
  // the parking lane.
  std::array<bool, 2> low_trees = {false, false};
  for (int side = 0; side < 2; ++side) {
    const float x = side == 0 ? sw + 1.1f : w - sw - 1.1f;
    if (sw < 3.f || rng.chance(0.6)) {
      street->parked_cars(x, 0.5f, len - 0.5f);
      continue;
    }
    low_trees[static_cast<size_t>(side)] = true;
    const float tree_x = side == 0 ? sw - 0.9f : w - sw + 0.9f;
    for (float y = rng.uniform(3.f, 7.f); y < len - 3.f; y += rng.uniform(5.f, 9.f)) {
      const float crown = rng.uniform(1.1f, 1.7f);
      const float base = rng.uniform(1.2f, 2.f);
      street->tree({tree_x, y}, kKerb, true, crown, true, base);
    }
  }
  if (w - 2.f * sw >= 11.f && rng.chance(0.85)) median(m, street, plan, pal, w, len, rng);
  // Traffic and deliveries stand in the lanes: what a drone flying down the street runs into.
  const int moving = rng.integer(10, 18);
  for (int i = 0; i < moving; ++i) {
    const bool left = rng.chance(0.5);
    const float lane =
        left ? 0.5f * w - 0.25f * (w - 2.f * sw) + 0.5f : 0.5f * w + 0.25f * (w - 2.f * sw) - 0.5f;
    const float heading = (left ? -1.5707963f : 1.5707963f) + rng.uniform(-0.05f, 0.05f);
    const bool lorry = rng.chance(0.35), van = rng.chance(0.3);
    const float car_len = rng.uniform(3.8f, 4.8f);
    // A few places along the lane: blocks, crossings and the spawn leave gaps of their own.
    for (int tries = 0; tries < 6; ++tries) {
      const float y = rng.uniform(4.f, len - 4.f);
      const float x = lane + rng.uniform(-0.6f, 0.6f);  // not dead centre in the lane
      if (lorry ? street->truck({x, y}, heading) : street->car({x, y}, heading, car_len, van))
        break;
    }
  }
  const Rect road{{sw + 0.3f, 2.f}, {w - sw - 0.3f, len - 2.f}};
  const int works = rng.integer(0, 2);
  for (int i = 0; i < works; ++i) street->roadworks(road);

  const Rect left{{0.f, 0.f}, {sw - 0.15f, len}}, right{{w - sw + 0.15f, 0.f}, {w, len}};
  for (int side = 0; side < 2; ++side) {
    const float lamp_x = side == 0 ? sw - 0.45f : w - sw + 0.45f;
    const Vector2f arm(side == 0 ? 1.f : -1.f, 0.f);
    for (float y = rng.uniform(3.f, 8.f); y < len - 2.f; y += rng.uniform(12.f, 18.f))
      street->lamp_post({lamp_x, y}, arm);
    if (sw >= 3.f && !low_trees[static_cast<size_t>(side)]) {
      const float tree_x = side == 0 ? sw - 1.3f : w - sw + 1.3f;
      const float max_r = sw - 1.6f;  // the canopy may overhang the road, not reach the facade
      for (float y = rng.uniform(4.f, 9.f); y < len - 3.f; y += rng.uniform(7.f, 12.f))
        street->tree({tree_x, y}, kKerb, true, max_r);
    }
    const Rect& pave = side == 0 ? left : right;
    const int benches = rng.integer(1, 4), bins = rng.integer(2, 4), signs = rng.integer(1, 3);
    for (int i = 0; i < benches; ++i) street->bench(pave, true, kKerb);
    for (int i = 0; i < bins; ++i) street->bin(pave, kKerb);
    for (int i = 0; i < signs; ++i) street->sign(pave, kKerb);
    const int planters = rng.integer(1, 5);
    for (int i = 0; i < planters; ++i) street->planter(pave, kKerb);
    if (sw >= 3.2f && rng.chance(0.5)) {
      const int cafes = rng.integer(1, 4);
      for (int i = 0; i < cafes; ++i) street->cafe_table(pave, kKerb);
    }
    if (sw >= 3.f && rng.chance(0.3)) {
      street->shelter(side == 0 ? 0.f : w, side == 0 ? 1.f : -1.f, len, kKerb);
    }
    if (sw >= 3.4f && rng.chance(0.4)) street->kiosk(pave, kKerb);
    if (rng.chance(0.35)) {
      const float y0 = rng.uniform(2.f, len - 16.f);
      street->scaffolding(side == 0 ? 0.f : w, side == 0 ? 1.f : -1.f, y0, rng.uniform(6.f, 14.f),
                          kKerb);
    }
  }
  for (float x : {sw - 0.4f, w - sw + 0.4f}) {
    if (!rng.chance(0.6)) continue;
    const float y = rng.uniform(3.f, len - 10.f);
    street->bollards({x, y}, {x, y + rng.uniform(4.f, 8.f)}, kKerb);
  }
}

// Paving, a fountain or monument off centre, planters with trees, benches, lamps and a kiosk.
void furnish_plaza(MeshBuilder* m, Street* street, FloorPlan* plan, const Palette& pal, float w,
                   float len, core::Rng& rng) {
  m->add_box({0.f, 0.f, -kGround}, {w, len, 0.f}, pal.pavement);
  const float offset = rng.uniform(7.f, 12.f);
  const float side = rng.chance(0.5) ? 1.f : -1.f;
  const Vector2f c(0.5f * w, 0.5f * len + side * offset);
  if (rng.chance(0.6)) {
    const float r = rng.uniform(2.f, 3.2f);
    m->add_prism({c.x(), c.y(), 0.f}, {c.x(), c.y(), 0.5f}, r, 24, pal.stone);
    m->add_prism({c.x(), c.y(), 0.f}, {c.x(), c.y(), 0.52f}, r - 0.25f, 24, pal.water);
    const float column = rng.uniform(1.5f, 2.4f);
    m->add_prism({c.x(), c.y(), 0.f}, {c.x(), c.y(), column}, 0.3f, 12, pal.stone);
    m->add_prism({c.x(), c.y(), column - 0.5f}, {c.x(), c.y(), column - 0.35f}, 0.9f, 16,
                 pal.stone);
    plan->take(Rect::around(c, {r, r}));
  } else {
    const float half = rng.uniform(0.8f, 1.2f), h = rng.uniform(1.2f, 2.f);
    m->add_box({c.x() - half, c.y() - half, 0.f}, {c.x() + half, c.y() + half, h}, pal.stone);
    m->add_blob({c.x(), c.y(), h + 0.85f}, {0.35f, 0.3f, 0.9f}, 0.3f, rng, pal.metal);
    m->add_blob({c.x(), c.y(), h + 1.95f}, {0.16f, 0.16f, 0.2f}, 0.1f, rng, pal.metal);
    plan->take(Rect::around(c, {half, half}));
  }
  // Market stalls in loose rows: closed huts in the band that hide the square behind them.
  const int stalls = static_cast<int>(w * len / rng.uniform(45.f, 80.f));
  for (int i = 0; i < stalls; ++i) street->kiosk(plan->area().shrunk(2.f), 0.f);
  const int planters = rng.integer(6, 12);
  for (int i = 0; i < planters; ++i) {
    const float crown = rng.uniform(1.2f, 1.8f);
    const auto p = plan->place({1.1f * crown, 1.1f * crown}, kGap, rng, plan->area().shrunk(2.5f));
    if (!p) continue;
    m->add_box({p->x() - 0.7f, p->y() - 0.7f, 0.f}, {p->x() + 0.7f, p->y() + 0.7f, 0.5f},
               pal.stone);
    m->add_box({p->x() - 0.6f, p->y() - 0.6f, 0.f}, {p->x() + 0.6f, p->y() + 0.6f, 0.53f},
               pal.soil);
    street->tree(*p, 0.53f, false, crown, false, rng.uniform(0.6f, 1.5f));
  }
  for (float x : {3.f, w - 3.f}) {
    for (float y = rng.uniform(3.f, 7.f); y < len - 2.f; y += rng.uniform(10.f, 14.f))
      street->lamp_post({x, y}, {x < 0.5f * w ? 1.f : -1.f, 0.f});
  }
  const Rect inner = plan->area().shrunk(0.5f);
  const int benches = rng.integer(4, 9), bins = rng.integer(2, 5), cafes = rng.integer(6, 14);
  for (int i = 0; i < benches; ++i) street->bench(inner, rng.chance(0.5), 0.f);
  for (int i = 0; i < bins; ++i) street->bin(inner, 0.f);
  for (int i = 0; i < cafes; ++i) street->cafe_table(inner, 0.f);
  if (rng.chance(0.4)) {
    if (const auto k = plan->place({1.3f, 1.f}, kGap, rng, inner)) {
      m->add_box({k->x() - 1.2f, k->y() - 0.9f, 0.f}, {k->x() + 1.2f, k->y() + 0.9f, 2.5f},
                 pal.facades.front());
      m->add_box({k->x() - 1.3f, k->y() - 1.f, 2.5f}, {k->x() + 1.3f, k->y() + 1.f, 2.65f},
                 pal.paint[0]);
    }
  }
  const float y = rng.chance(0.5) ? 1.5f : len - 1.5f;
  street->bollards({2.f, y}, {w - 2.f, y}, 0.f);
}

// Breaks the straight canyon: buildings that stand forward of the row on alternate sides, deep
// enough that the street jogs round them (a clear view down its length is rare), a corner block
// that turns one end into an L, or a yard wall with a gate. Every block leaves a passage at least
// 6 m wide and keeps off the spawn, so the street stays one region. Returns the tallest roof.
float shape_street(Street* street, float w, float len, float min_h, float max_h, core::Rng& rng) {
  float top = 0.f;
  const double end = rng.uniform();
  const bool far = rng.chance(0.5);
  // The forward blocks keep out of the 18 m at the end the corner block or yard takes.
  const float lo = far ? 3.f : 18.f, hi = far ? len - 18.f : len - 3.f;
  const int forward = rng.integer(3, 5);
  bool left = rng.chance(0.5);
  float y = lo + rng.uniform(0.f, 5.f);
  for (int i = 0; i < forward && y < hi - 4.f; ++i) {
    const float l = rng.uniform(6.f, 14.f);
    const float d = std::min(rng.uniform(0.3f, 0.6f) * w, w - 6.f);
    const float y1 = std::min(y + l, hi);
    const bool clear_of_spawn = std::abs(0.5f * (y + y1) - 0.5f * len) > 0.5f * (y1 - y) + 2.f;
    if (clear_of_spawn && y1 - y > 4.f) {
      const Rect r = left ? Rect{{0.f, y}, {d, y1}} : Rect{{w - d, y}, {w, y1}};
      top = std::max(top, street->block(r, min_h, max_h));
      left = !left;
    }
    y = y1 + rng.uniform(3.5f, 7.f);
  }
  if (end < 0.5) {
    // The street turns: a corner block leaves an arm 7..10 m wide along one side.
    const float arm = rng.uniform(7.f, std::min(10.f, w - 4.f));
    const float l = rng.uniform(10.f, 16.f);
    const bool left = rng.chance(0.5);
    const float y0 = far ? len - l : 0.f, y1 = far ? len : l;
    const Rect r = left ? Rect{{0.f, y0}, {w - arm, y1}} : Rect{{arm, y0}, {w, y1}};
    top = std::max(top, street->block(r, min_h, max_h));
  } else {
    // A yard behind a wall, reached through a gate.
    const float yard = rng.uniform(10.f, 15.f);
    const float gate = rng.uniform(3.f, 4.5f);
    const float x0 = rng.uniform(1.f, w - 1.f - gate);
    street->gate_wall(far ? len - yard : yard - 0.4f, x0, x0 + gate, w);
  }
  return top;
}

}  // namespace

SceneLayout build_urban(uint64_t seed) {
  core::Rng rng(seed);
  SceneLayout out;
  const bool plaza = rng.chance(0.3);
  const float w = plaza ? rng.uniform(22.f, 26.f) : rng.uniform(16.f, 26.f);
  const float len = plaza ? rng.uniform(45.f, 58.f) : rng.uniform(45.f, 70.f);
  const Palette pal = make_palette(&out, rng);
  MeshBuilder& m = out.mesh;
  FloorPlan plan({{0.f, 0.f}, {w, len}});
  plan.take(Rect::around({0.5f * w, 0.5f * len}, {0.75f, 0.75f}));  // the spawn point
  Street street(&m, pal, &rng, &plan);

  // Four continuous rows close the space; the side rows run past the ends to close the corners.
  const float min_h = 8.f, max_h = plaza ? 26.f : 22.f;
  float top =
      street.buildings({{0.f, -kDepth}, {0.f, 1.f}, {1.f, 0.f}, len + 2.f * kDepth}, min_h, max_h);
  top = std::max(top, street.buildings({{w, -kDepth}, {0.f, 1.f}, {-1.f, 0.f}, len + 2.f * kDepth},
                                       min_h, max_h));
  top = std::max(top, street.buildings({{0.f, 0.f}, {1.f, 0.f}, {0.f, 1.f}, w}, min_h, max_h));
  top = std::max(top, street.buildings({{0.f, len}, {1.f, 0.f}, {0.f, -1.f}, w}, min_h, max_h));

  top = std::max(top, shape_street(&street, w, len, min_h, max_h, rng));
  if (plaza) {
    furnish_plaza(&m, &street, &plan, pal, w, len, rng);
  } else {
    furnish_street(&m, &street, &plan, pal, w, len, rng);
  }
  out.bounds = {{0.f, 0.f, 0.f}, {w, len, top}};
  out.flight_z_min = 0.8f;
  out.flight_z_max = 2.f;
  return out;
}

}  // namespace skytopia::scene::procedural
