#include "engine/scene/procedural/vegetation.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "engine/core/rng.h"

namespace skytopia::scene::procedural {
namespace {

using Eigen::Vector2f;
using Eigen::Vector3f;

constexpr float kGround = 0.3f;      // ground slab thickness
constexpr float kCanopyBase = 2.4f;  // tall trees' canopies stay above the 2 m flight band
constexpr float kGap = 0.95f;  // between footprints in the band: 0.2 m drone + 2 x 0.25 m planner
                               // inflation + margin, so every passage stays flyable
constexpr float kTwoPi = 6.2831853f;

struct Palette {
  uint16_t ground, path, soil, wood, stone, rock, edge, hedge, conifer, moss;
  std::array<uint16_t, 2> bark;
  std::array<uint16_t, 3> leaves;
  std::array<uint16_t, 3> flowers;
};

Palette make_palette(SceneLayout* out, bool garden, core::Rng& rng) {
  Palette p;
  const Vector3f dark(0.15f, 0.12f, 0.08f);
  const Vector3f earth(0.36f, 0.27f, 0.18f);
  if (garden || rng.chance(0.6)) {
    const Vector3f green = garden ? Vector3f(0.3f, 0.55f, 0.2f) : Vector3f(0.28f, 0.42f, 0.18f);
    const Vector3f patches = garden ? Vector3f(0.45f, 0.55f, 0.25f) : earth;
    p.ground =
        out->add_material(make_material(TextureKind::kGrass, green, patches, 0.03f, 0.3f, rng));
  } else {
    p.ground = out->add_material(make_material(TextureKind::kSoil, {0.34f, 0.26f, 0.17f},
                                               {0.45f, 0.38f, 0.2f}, 0.2f, 0.35f, rng));
  }
  const TextureKind path = rng.chance(0.5) ? TextureKind::kPavement : TextureKind::kSoil;
  p.path = out->add_material(
      make_material(path, {0.62f, 0.58f, 0.52f}, {0.4f, 0.38f, 0.35f}, 0.4f, 0.2f, rng));
  p.soil = out->add_material(
      make_material(TextureKind::kSoil, earth * 0.8f, {0.5f, 0.45f, 0.4f}, 0.08f, 0.3f, rng));
  p.wood = out->add_material(
      make_material(TextureKind::kPlanks, {0.5f, 0.36f, 0.22f}, dark, 0.12f, 0.3f, rng));
  p.stone = out->add_material(
      make_material(TextureKind::kConcrete, {0.6f, 0.58f, 0.55f}, dark, 0.3f, 0.2f, rng));
  p.rock = out->add_material(
      make_material(TextureKind::kConcrete, {0.5f, 0.5f, 0.48f}, dark, 0.25f, 0.35f, rng));
  p.edge = out->add_material(make_material(TextureKind::kFoliage, {0.14f, 0.28f, 0.1f},
                                           {0.22f, 0.38f, 0.14f}, 0.4f, 0.45f, rng));
  p.hedge = out->add_material(make_material(TextureKind::kFoliage, {0.16f, 0.36f, 0.12f},
                                            {0.26f, 0.46f, 0.16f}, 0.06f, 0.35f, rng));
  p.conifer =
      out->add_material(make_material(TextureKind::kFoliage, {0.1f, 0.24f, 0.12f},
                                      {0.18f, 0.32f, 0.16f}, rng.uniform(0.04f, 0.09f), 0.4f, rng));
  p.moss = out->add_material(make_material(TextureKind::kBark, {0.3f, 0.32f, 0.2f},
                                           {0.15f, 0.18f, 0.1f}, 0.15f, 0.3f, rng));
  p.bark[0] = out->add_material(make_material(TextureKind::kBark, {0.42f, 0.34f, 0.26f},
                                              {0.18f, 0.14f, 0.1f}, 0.2f, 0.25f, rng));
  p.bark[1] = out->add_material(make_material(TextureKind::kBark, {0.6f, 0.58f, 0.52f},
                                              {0.25f, 0.24f, 0.22f}, 0.3f, 0.25f, rng));
  const std::array<Vector3f, 4> greens = {
      {{0.2f, 0.4f, 0.13f}, {0.28f, 0.45f, 0.16f}, {0.16f, 0.32f, 0.12f}, {0.5f, 0.42f, 0.12f}}};
  for (auto& l : p.leaves) {
    const Vector3f a = pick(greens, rng);
    const Vector3f b = pick(greens, rng) * 1.2f;
    l = out->add_material(make_material(TextureKind::kFoliage, a, b, 0.1f, 0.45f, rng));
  }
  const std::array<Vector3f, 5> blossom = {{{0.85f, 0.2f, 0.25f},
                                            {0.9f, 0.8f, 0.2f},
                                            {0.6f, 0.3f, 0.75f},
                                            {0.95f, 0.95f, 0.9f},
                                            {0.95f, 0.5f, 0.15f}}};
  for (auto& f : p.flowers) {
    const Vector3f b = pick(blossom, rng);
    f = out->add_material(
        make_material(TextureKind::kFoliage, {0.22f, 0.42f, 0.15f}, b, 0.04f, 0.4f, rng));
  }
  return p;
}

class Planting {
 public:
  Planting(MeshBuilder* mesh, const Palette& pal, core::Rng* rng, FloorPlan* plan)
      : m_(*mesh), pal_(pal), rng_(*rng), plan_(*plan) {}

  // A tree: an irregular trunk, a few branches and a canopy of lumpy blobs above the flight band.
  // `low_branches` dead or living limbs reach sideways into the band, the hazard a drone meets
  // under real canopies; the footprint then covers their reach.
  bool tree(float min_h, float max_h, float gap, int low_branches = 0) {
    const float r = rng_.uniform(0.1f, 0.4f);
    const float reach = low_branches > 0 ? rng_.uniform(0.7f, 1.2f) : 0.f;
    const float half = std::max(1.6f * r + 0.1f, reach + 0.15f);  // flare, drift, limbs
    const auto c = plan_.place({half, half}, gap, rng_);
    if (!c) return false;
    TrunkShape t;
    const float lean_x = rng_.uniform(-0.04f, 0.04f);
    const float lean_y = rng_.uniform(-0.04f, 0.04f);
    t.base = {c->x(), c->y(), -0.1f};
    t.axis = Vector3f(lean_x, lean_y, 1.f).normalized();
    t.length = rng_.uniform(min_h, max_h);
    t.radius_base = r;
    t.radius_top = r * rng_.uniform(0.35f, 0.6f);
    t.flare = rng_.uniform(0.25f, 0.6f);
    t.wobble = rng_.uniform(0.02f, 0.045f);
    t.roughness = 0.08f;
    t.rings = 10;
    t.sides = r > 0.25f ? 12 : 10;
    const uint16_t bark = pal_.bark[rng_.chance(0.75) ? 0 : 1];
    m_.add_trunk(t, rng_, bark);
    for (int i = 0; i < low_branches; ++i) limb(t, reach, bark);
    const Vector3f top = t.base + t.length * t.axis;
    const int branches = rng_.integer(0, 3);
    for (int i = 0; i < branches; ++i) {
      const float z =
          rng_.uniform(kCanopyBase + 0.3f, std::max(kCanopyBase + 0.4f, 0.8f * t.length));
      const float a = rng_.uniform(0.f, kTwoPi);
      const float rise = rng_.uniform(0.7f, 1.5f);
      TrunkShape b;
      b.base = t.base + (z / t.axis.z()) * t.axis;
      b.axis = Vector3f(std::cos(a), std::sin(a), rise).normalized();
      b.length = rng_.uniform(1.5f, 3.f);
      b.radius_base = 0.35f * r;
      b.radius_top = 0.12f * r + 0.01f;
      b.flare = 0.f;
      b.wobble = 0.03f;
      b.rings = 4;
      b.sides = 6;
      m_.add_trunk(b, rng_, bark);
    }
    const uint16_t leaves = pal_.leaves[static_cast<size_t>(rng_.integer(0, 2))];
    const int blobs = rng_.integer(2, 4);
    for (int i = 0; i < blobs; ++i) {
      const Vector2f off = uniform2(rng_, Vector2f::Constant(-1.2f), Vector2f::Constant(1.2f));
      const float rxy = rng_.uniform(1.3f, 2.8f);
      const float rz = rng_.uniform(1.f, 1.9f);
      const float drop = rng_.uniform(0.f, 1.5f);
      const float cz = std::max(top.z() - drop, kCanopyBase + 1.15f * rz);
      const float squash = rng_.uniform(0.8f, 1.f);
      m_.add_blob({top.x() + off.x(), top.y() + off.y(), cz}, {rxy, rxy * squash, rz}, 0.3f, rng_,
                  leaves, 9, 16);
    }
    return true;
  }

  // A limb leaving trunk `t` between 1.0 and 1.9 m, nearly level, at most `reach` long.
  void limb(const TrunkShape& t, float reach, uint16_t bark) {
    const float z = rng_.uniform(1.0f, 1.9f);
    const float a = rng_.uniform(0.f, kTwoPi);
    const float rise = rng_.uniform(-0.1f, 0.35f);
    TrunkShape b;
    b.base = t.base + ((z + 0.1f) / t.axis.z()) * t.axis;
    b.axis = Vector3f(std::cos(a), std::sin(a), rise).normalized();
    b.length = rng_.uniform(0.6f, 1.f) * (reach - 0.2f);
    b.radius_base = std::min(0.09f, 0.4f * t.radius_base);
    b.radius_top = 0.02f;
    b.flare = 0.f;
    b.wobble = 0.02f;
    b.rings = 3;
    b.sides = 6;
    m_.add_trunk(b, rng_, bark);
  }

  // A young conifer: its cone of needles starts 0.6..1.5 m up, so it fills the band.
  bool conifer(float gap) {
    const float radius = rng_.uniform(0.7f, 1.4f);
    const float half = 1.2f * radius + 0.15f;  // roughness and drift of the cone
    const auto c = plan_.place({half, half}, gap, rng_);
    if (!c) return false;
    const float height = rng_.uniform(3.5f, 7.f);
    TrunkShape stem;
    stem.base = {c->x(), c->y(), -0.05f};
    stem.length = height;
    stem.radius_base = rng_.uniform(0.06f, 0.12f);
    stem.radius_top = 0.03f;
    stem.flare = 0.2f;
    stem.wobble = 0.01f;
    stem.rings = 4;
    stem.sides = 8;
    m_.add_trunk(stem, rng_, pal_.bark[0]);
    TrunkShape cone;
    const float z0 = rng_.uniform(0.6f, 1.5f);
    cone.base = {c->x(), c->y(), z0};
    cone.length = height - z0 + 0.3f;
    cone.radius_base = radius;
    cone.radius_top = 0.05f;
    cone.flare = 0.f;
    cone.wobble = 0.02f;
    cone.roughness = 0.15f;
    cone.rings = 6;
    cone.sides = 12;
    m_.add_trunk(cone, rng_, pal_.conifer);
    return true;
  }

  // A hedgerow: a chain of overlapping bushes 1..2 m high along x or y, broken by gaps the drone
  // can pass (each stretch is one footprint, so the plan's gap separates the stretches).
  void hedgerow(const Rect& within, uint16_t mat) {
    const bool along_x = rng_.chance(0.5);
    const int stretches = rng_.integer(2, 4);
    const float thick = rng_.uniform(0.7f, 1.2f);
    const Vector2f start = uniform2(rng_, within.min, within.max);
    float s = 0.f;
    for (int k = 0; k < stretches; ++k) {
      const float len = rng_.uniform(2.f, 5.f);
      const Vector2f a = start + (along_x ? Vector2f(s, 0.f) : Vector2f(0.f, s));
      const Vector2f b = a + (along_x ? Vector2f(len, thick) : Vector2f(thick, len));
      const Rect fp{a, b};
      s += len + rng_.uniform(1.1f, 2.f);
      if (!plan_.fits(fp, kGap, within)) continue;
      plan_.take(fp);
      const float h = rng_.uniform(1.f, 2.f);
      const float r = 0.5f * thick / 1.1f;
      for (float u = 1.1f * r; u < len - 1.1f * r + 1e-3f; u += rng_.uniform(0.5f, 0.9f) * r) {
        const Vector2f p = a + (along_x ? Vector2f(u, 0.5f * thick) : Vector2f(0.5f * thick, u));
        const float rz = 0.5f * h * rng_.uniform(0.85f, 1.f);
        m_.add_blob({p.x(), p.y(), 0.9f * rz}, {r, r, rz}, 0.3f, rng_, mat, 6, 10);
      }
    }
  }

  // A sapling: a thin trunk with a small crown inside the flight band, the clutter between trees.
  bool sapling(float gap) {
    const float crown = rng_.uniform(0.35f, 0.8f);
    const auto c = plan_.place({1.1f * crown, 1.1f * crown}, gap, rng_);
    if (!c) return false;
    TrunkShape t;
    t.base = {c->x(), c->y(), -0.05f};
    t.length = rng_.uniform(1.8f, 3.5f);
    t.radius_base = rng_.uniform(0.03f, 0.07f);
    t.radius_top = 0.5f * t.radius_base;
    t.flare = 0.1f;
    t.wobble = 0.02f;
    t.rings = 5;
    t.sides = 6;
    m_.add_trunk(t, rng_, pal_.bark[rng_.chance(0.5) ? 0 : 1]);
    const float rz = rng_.uniform(0.6f, 1.2f) * crown;
    const uint16_t leaves = pal_.leaves[static_cast<size_t>(rng_.integer(0, 2))];
    m_.add_blob({c->x(), c->y(), t.length - 0.3f * rz}, {crown, crown, rz}, 0.3f, rng_, leaves, 7,
                12);
    return true;
  }

  // A bush reaching into the flight band; its lower part is sunk into the ground.
  bool bush(float min_r, float max_r, float gap, const Rect& within, uint16_t mat) {
    const float rxy = rng_.uniform(min_r, max_r);
    // At least ~1.5 m tall: a bush the drone could hop over would not be in its way.
    const float round = rng_.uniform(0.6f, 1.f) * rxy;
    const float tall = rng_.uniform(0.9f, 1.2f);
    const float rz = std::max(round, tall);
    const float half = 1.1f * rxy;
    const auto c = plan_.place({half, half}, gap, rng_, within);
    if (!c) return false;
    const float squash = rng_.uniform(0.8f, 1.f);
    m_.add_blob({c->x(), c->y(), 0.6f * rz}, {rxy, rxy * squash, rz}, 0.3f, rng_, mat, 7, 12);
    return true;
  }

  // A fruit or park tree whose crown starts 1..2 m up: a short trunk under one low blob.
  bool low_crown_tree(float gap, const Rect& within) {
    const float crown = rng_.uniform(1.f, 1.8f);
    const auto c = plan_.place({1.1f * crown, 1.1f * crown}, gap, rng_, within);
    if (!c) return false;
    TrunkShape t;
    t.base = {c->x(), c->y(), -0.05f};
    t.length = rng_.uniform(1.8f, 2.6f);
    t.radius_base = rng_.uniform(0.08f, 0.16f);
    t.radius_top = 0.6f * t.radius_base;
    t.flare = 0.3f;
    t.wobble = 0.03f;
    t.rings = 5;
    t.sides = 8;
    m_.add_trunk(t, rng_, pal_.bark[rng_.chance(0.5) ? 0 : 1]);
    const float rz = rng_.uniform(0.8f, 1.3f);
    const float bottom = rng_.uniform(1.f, 2.f);
    const uint16_t leaves = pal_.leaves[static_cast<size_t>(rng_.integer(0, 2))];
    m_.add_blob({c->x(), c->y(), bottom + 1.1f * rz}, {crown, crown * 0.9f, rz}, 0.3f, rng_, leaves,
                8, 14);
    return true;
  }

  // Ferns and ground cover: flat blobs under the flight band.
  bool ground_cover(const Rect& within) {
    const float rxy = rng_.uniform(0.25f, 0.6f);
    const auto c = plan_.place({1.1f * rxy, 1.1f * rxy}, 0.2f, rng_, within, 10);
    if (!c) return false;
    const float rz = rng_.uniform(0.12f, 0.3f);
    const uint16_t leaves = pal_.leaves[static_cast<size_t>(rng_.integer(0, 2))];
    m_.add_blob({c->x(), c->y(), 0.1f}, {rxy, rxy, rz}, 0.3f, rng_, leaves, 5, 10);
    return true;
  }

  bool rock() {
    const float r = rng_.uniform(0.3f, 0.9f);
    const auto c = plan_.place({1.1f * r, 1.1f * r}, 0.8f, rng_);
    if (!c) return false;
    const float rz = rng_.uniform(0.4f, 0.8f) * r;
    m_.add_blob({c->x(), c->y(), 0.2f * rz}, {r, 0.8f * r, rz}, 0.35f, rng_, pal_.rock, 6, 10);
    return true;
  }

  // A fallen log: a trunk lying on the ground, below the flight band.
  bool log() {
    const float len = rng_.uniform(2.5f, 5.5f);
    const float a = rng_.uniform(0.f, 3.14159265f);
    const float r = rng_.uniform(0.14f, 0.26f);
    const Vector2f dir(std::cos(a), std::sin(a));
    const Vector2f half = 0.5f * len * dir.cwiseAbs() + Vector2f::Constant(r + 0.1f);
    const auto c = plan_.place(half, 0.8f, rng_);
    if (!c) return false;
    TrunkShape t;
    t.base = Vector3f(c->x() - 0.5f * len * dir.x(), c->y() - 0.5f * len * dir.y(), 0.8f * r);
    t.axis = Vector3f(dir.x(), dir.y(), 0.f);
    t.length = len;
    t.radius_base = r;
    t.radius_top = 0.8f * r;
    t.flare = 0.f;
    t.wobble = 0.01f;
    t.rings = 6;
    m_.add_trunk(t, rng_, pal_.moss);  // logs on the ground grow moss
    return true;
  }

  // Large foliage masses along the boundary, half outside, so the treeline is not a flat wall.
  void edge_blobs(const Rect& area, float height) {
    const float w = area.size().x(), d = area.size().y();
    for (int side = 0; side < 4; ++side) {
      const float length = side < 2 ? w : d;
      for (float s = rng_.uniform(0.f, 4.f); s < length; s += rng_.uniform(3.f, 7.f)) {
        const float r = rng_.uniform(1.2f, 2.4f);
        const float out = rng_.uniform(0.45f, 0.7f) * r;  // how far the centre sits outside
        Vector2f c;
        switch (side) {
          case 0:
            c = {area.min.x() + s, area.min.y() - out};
            break;
          case 1:
            c = {area.min.x() + s, area.max.y() + out};
            break;
          case 2:
            c = {area.min.x() - out, area.min.y() + s};
            break;
          default:
            c = {area.max.x() + out, area.min.y() + s};
            break;
        }
        const Rect fp = Rect::around(c, {1.1f * r, 1.1f * r});
        if (!plan_.fits(
                fp, 0.8f,
                Rect{area.min - Vector2f::Constant(3.f), area.max + Vector2f::Constant(3.f)}))
          continue;
        plan_.take(fp);
        const float rz = rng_.uniform(0.5f, 0.9f) * height;
        m_.add_blob({c.x(), c.y(), 0.3f * rz}, {r, r, rz}, 0.3f, rng_, pal_.edge, 8, 14);
      }
    }
  }

 private:
  MeshBuilder& m_;
  const Palette& pal_;
  core::Rng& rng_;
  FloorPlan& plan_;
};

// Clearings joined by paths: kept open first, so the planting below fills only the rest. The
// first clearing is the spawn at the centre; paths run in two legs (an L), and are laid as slabs
// 2 cm proud of the ground, below anything that matters.
void clearings(MeshBuilder* m, FloorPlan* plan, const Palette& pal, core::Rng& rng) {
  const Rect area = plan->area();
  std::vector<Vector2f> centres = {area.centre()};
  const int extra = rng.integer(1, 3);
  for (int i = 0; i < extra; ++i) {
    centres.push_back(
        uniform2(rng, area.min + Vector2f::Constant(4.f), area.max - Vector2f::Constant(4.f)));
  }
  for (const Vector2f& c : centres) {
    const float r = rng.uniform(1.8f, 3.2f);
    plan->take(Rect::around(c, {r, r}));
  }
  for (size_t i = 1; i < centres.size(); ++i) {
    const Vector2f a = centres[i - 1], b = centres[i];
    const float w = 0.5f * rng.uniform(1.f, 1.5f);
    const Vector2f corner(b.x(), a.y());
    for (const auto& [p, q] : {std::pair{a, corner}, std::pair{corner, b}}) {
      const Rect leg{p.cwiseMin(q) - Vector2f::Constant(w), p.cwiseMax(q) + Vector2f::Constant(w)};
      m->add_box({leg.min.x(), leg.min.y(), -0.1f}, {leg.max.x(), leg.max.y(), 0.02f}, pal.path);
      plan->take(leg);
    }
  }
}

// Dense woodland: trunks of every thickness, some with low limbs, young conifers and bushes that
// fill the band, hedgerows with gaps, saplings, logs and rocks.
void woodland(MeshBuilder* m, Planting* plant, FloorPlan* plan, const Palette& pal,
              core::Rng& rng) {
  const Rect area = plan->area();
  const float a = area.size().x() * area.size().y();
  plant->edge_blobs(area, 4.f);
  clearings(m, plan, pal, rng);
  const int hedgerows = static_cast<int>(a / rng.uniform(70.f, 120.f));
  for (int i = 0; i < hedgerows; ++i) {
    plant->hedgerow(area, pal.leaves[static_cast<size_t>(rng.integer(0, 2))]);
  }
  // Bushes and conifers first: they fill their footprints, so they block the most line of sight
  // for the floor they take; trees and saplings then fill the gaps.
  const int conifers = static_cast<int>(a / rng.uniform(18.f, 35.f));
  for (int i = 0; i < conifers; ++i) plant->conifer(kGap);
  const int bushes = static_cast<int>(a / rng.uniform(8.f, 14.f));
  for (int i = 0; i < bushes; ++i) {
    plant->bush(0.7f, 1.7f, kGap, area, pal.leaves[static_cast<size_t>(rng.integer(0, 2))]);
  }
  const int trees = static_cast<int>(a / rng.uniform(10.f, 16.f));
  for (int i = 0; i < trees; ++i) {
    const int limbs = rng.chance(0.4) ? rng.integer(1, 3) : 0;
    plant->tree(6.f, 11.f, kGap, limbs);
  }
  const int saplings = static_cast<int>(a / rng.uniform(20.f, 45.f));
  for (int i = 0; i < saplings; ++i) plant->sapling(kGap);
  const int cover = static_cast<int>(a / rng.uniform(10.f, 20.f));
  for (int i = 0; i < cover; ++i) plant->ground_cover(area);
  const int rocks = rng.integer(2, 8), logs = rng.integer(1, 4);
  for (int i = 0; i < rocks; ++i) plant->rock();
  for (int i = 0; i < logs; ++i) plant->log();
}

// Raised beds, hedges, paths, a shed and a pergola among a few trees and shrubs.
void garden(MeshBuilder* m, Planting* plant, FloorPlan* plan, const Palette& pal, core::Rng& rng) {
  const Rect area = plan->area();
  const Vector2f size = area.size();
  // Paths across the lawn: flat slabs, 3 cm proud, that do not obstruct anything.
  const float px = rng.uniform(0.3f, 0.7f) * size.x(), pw = rng.uniform(1.2f, 2.f);
  m->add_box({px - 0.5f * pw, 0.f, -kGround}, {px + 0.5f * pw, size.y(), 0.03f}, pal.path);
  plan->take({{px - 0.5f * pw, 0.f}, {px + 0.5f * pw, size.y()}});
  if (rng.chance(0.6)) {
    const float py = rng.uniform(0.3f, 0.7f) * size.y();
    m->add_box({0.f, py - 0.5f * pw, -kGround}, {size.x(), py + 0.5f * pw, 0.03f}, pal.path);
    plan->take({{0.f, py - 0.5f * pw}, {size.x(), py + 0.5f * pw}});
  }
  const Rect inner = area.shrunk(0.8f);
  const int beds = rng.integer(3, 7);
  for (int i = 0; i < beds; ++i) {
    const bool along_x = rng.chance(0.5);
    const float l = rng.uniform(2.f, 5.f), bw = rng.uniform(1.f, 1.6f);
    const Vector2f half = along_x ? Vector2f(0.5f * l, 0.5f * bw) : Vector2f(0.5f * bw, 0.5f * l);
    const auto c = plan->place(half, 1.f, rng, inner);
    if (!c) continue;
    const float h = rng.uniform(0.25f, 0.45f);
    const uint16_t edge = rng.chance(0.5) ? pal.wood : pal.stone;
    m->add_box({c->x() - half.x(), c->y() - half.y(), 0.f},
               {c->x() + half.x(), c->y() + half.y(), h}, edge);
    m->add_box({c->x() - half.x() + 0.07f, c->y() - half.y() + 0.07f, 0.f},
               {c->x() + half.x() - 0.07f, c->y() + half.y() - 0.07f, h + 0.02f}, pal.soil);
    const uint16_t flowers = pal.flowers[static_cast<size_t>(rng.integer(0, 2))];
    for (float u = -half.x() + 0.3f; u < half.x() - 0.2f; u += rng.uniform(0.35f, 0.6f)) {
      for (float v = -half.y() + 0.3f; v < half.y() - 0.2f; v += rng.uniform(0.35f, 0.6f)) {
        const float r = rng.uniform(0.14f, 0.26f);
        const float rz = rng.uniform(0.15f, 0.35f);
        m->add_blob({c->x() + u, c->y() + v, h + 0.5f * rz}, {r, r, rz}, 0.25f, rng, flowers, 5, 8);
      }
    }
  }
  // Clipped hedges 1.4..2 m high split the lawn into rooms; the plan's gap leaves the openings.
  const int hedges = static_cast<int>(size.x() * size.y() / rng.uniform(40.f, 70.f));
  for (int i = 0; i < hedges; ++i) {
    const bool along_x = rng.chance(0.5);
    const float l = rng.uniform(3.f, 9.f), t = rng.uniform(0.6f, 1.f);
    const Vector2f half = along_x ? Vector2f(0.5f * l, 0.5f * t) : Vector2f(0.5f * t, 0.5f * l);
    const auto c = plan->place(half, kGap, rng, inner);
    if (!c) continue;
    const float h = rng.uniform(1.4f, 2.f);
    m->add_box({c->x() - half.x(), c->y() - half.y(), 0.f},
               {c->x() + half.x(), c->y() + half.y(), h}, pal.hedge);
  }
  if (rng.chance(0.4)) {
    if (const auto c = plan->place({1.4f, 1.1f}, 1.2f, rng, inner)) {
      m->add_box({c->x() - 1.25f, c->y() - 1.f, 0.f}, {c->x() + 1.25f, c->y() + 1.f, 2.2f},
                 pal.wood);
      m->add_box({c->x() - 1.4f, c->y() - 1.1f, 2.2f}, {c->x() + 1.4f, c->y() + 1.1f, 2.32f},
                 pal.stone);
    }
  }
  if (rng.chance(0.35)) {
    // A pergola: the drone can fly between its posts, under its beams.
    if (const auto c = plan->place({1.5f, 1.5f}, 1.2f, rng, inner)) {
      for (int k = 0; k < 4; ++k) {
        const Vector2f p = *c + Vector2f((k & 1) ? 1.4f : -1.4f, (k & 2) ? 1.4f : -1.4f);
        m->add_box({p.x() - 0.07f, p.y() - 0.07f, 0.f}, {p.x() + 0.07f, p.y() + 0.07f, 2.6f},
                   pal.wood);
      }
      for (float y : {-1.4f, 1.4f})
        m->add_box({c->x() - 1.5f, c->y() + y - 0.06f, 2.6f},
                   {c->x() + 1.5f, c->y() + y + 0.06f, 2.78f}, pal.wood);
      for (float x = -1.2f; x <= 1.21f; x += 0.6f)
        m->add_box({c->x() + x - 0.04f, c->y() - 1.5f, 2.78f},
                   {c->x() + x + 0.04f, c->y() + 1.5f, 2.9f}, pal.wood);
    }
  }
  const int trees = rng.integer(3, 8);
  for (int i = 0; i < trees; ++i) plant->tree(4.5f, 7.5f, kGap, rng.chance(0.3) ? 1 : 0);
  const int fruit = static_cast<int>(size.x() * size.y() / rng.uniform(35.f, 60.f));
  for (int i = 0; i < fruit; ++i) plant->low_crown_tree(kGap, inner);
  const int conifers = rng.integer(0, 5);
  for (int i = 0; i < conifers; ++i) plant->conifer(kGap);
  const int shrubs = static_cast<int>(size.x() * size.y() / rng.uniform(25.f, 40.f));
  for (int i = 0; i < shrubs; ++i) {
    const uint16_t mat = rng.chance(0.3) ? pal.flowers[0] : pal.hedge;
    plant->bush(0.4f, 0.9f, kGap, inner, mat);
  }
  const int benches = rng.integer(1, 3);
  for (int i = 0; i < benches; ++i) {
    if (const auto c = plan->place({0.9f, 0.3f}, 1.f, rng, inner)) {
      m->add_box({c->x() - 0.9f, c->y() - 0.25f, 0.4f}, {c->x() + 0.9f, c->y() + 0.25f, 0.46f},
                 pal.wood);
      m->add_box({c->x() - 0.9f, c->y() + 0.2f, 0.46f}, {c->x() + 0.9f, c->y() + 0.26f, 0.9f},
                 pal.wood);
      for (float x : {-0.75f, 0.7f})
        m->add_box({c->x() + x, c->y() - 0.22f, 0.f}, {c->x() + x + 0.06f, c->y() + 0.22f, 0.4f},
                   pal.stone);
    }
  }
}

}  // namespace

SceneLayout build_vegetation(uint64_t seed) {
  core::Rng rng(seed);
  SceneLayout out;
  const bool is_garden = rng.chance(0.35);
  // A little larger than the open woods of old: the clutter in the band takes a share of the floor.
  const float sx = rng.uniform(26.f, 38.f);
  const float sy = rng.uniform(26.f, 38.f);
  const Palette pal = make_palette(&out, is_garden, rng);
  MeshBuilder& m = out.mesh;
  m.add_box({0.f, 0.f, -kGround}, {sx, sy, 0.f}, pal.ground);
  // The boundary: a hedge (garden) or a dense treeline (woodland), its inner face on the bounds.
  const float wall_h = is_garden ? rng.uniform(2.2f, 3.5f) : rng.uniform(4.f, 7.f);
  const uint16_t wall = is_garden ? pal.hedge : pal.edge;
  const float t = 1.5f;
  m.add_box({-t, -t, -kGround}, {sx + t, 0.f, wall_h}, wall);
  m.add_box({-t, sy, -kGround}, {sx + t, sy + t, wall_h}, wall);
  m.add_box({-t, 0.f, -kGround}, {0.f, sy, wall_h}, wall);
  m.add_box({sx, 0.f, -kGround}, {sx + t, sy, wall_h}, wall);

  FloorPlan plan({{0.f, 0.f}, {sx, sy}});
  plan.take(Rect::around({0.5f * sx, 0.5f * sy}, {0.8f, 0.8f}));  // the spawn point
  Planting planting(&m, pal, &rng, &plan);
  if (is_garden) {
    garden(&m, &planting, &plan, pal, rng);
  } else {
    woodland(&m, &planting, &plan, pal, rng);
  }
  out.bounds = {{0.f, 0.f, 0.f}, {sx, sy, is_garden ? 8.f : 10.f}};
  out.flight_z_min = 0.8f;
  out.flight_z_max = 2.f;
  return out;
}

}  // namespace skytopia::scene::procedural
