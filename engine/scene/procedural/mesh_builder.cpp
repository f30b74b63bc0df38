#include "engine/scene/procedural/mesh_builder.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "engine/core/error.h"

namespace skytopia::scene::procedural {
namespace {

constexpr float kTwoPi = 6.28318530717958647692f;

}  // namespace

void tangent_frame(const Eigen::Vector3f& axis, Eigen::Vector3f* u, Eigen::Vector3f* v) {
  // +x as the helper keeps (u, v) = (x, y) for vertical axes, so prisms and trunks start their
  // rings on the +x side, which makes meshes easy to read in a viewer.
  const Eigen::Vector3f helper =
      std::abs(axis.x()) < 0.9f ? Eigen::Vector3f::UnitX() : Eigen::Vector3f::UnitY();
  *u = (helper - axis * axis.dot(helper)).normalized();
  *v = axis.cross(*u);
}

void MeshBuilder::add_triangle(uint32_t a, uint32_t b, uint32_t c, uint16_t material) {
  mesh_.triangles.push_back({a, b, c});
  material_.push_back(material);
}

uint32_t MeshBuilder::add_box(const Eigen::Vector3f& min, const Eigen::Vector3f& max,
                              uint16_t material) {
  return add_oriented_box(0.5f * (min + max), 0.5f * (max - min), Eigen::Matrix3f::Identity(),
                          material);
}

uint32_t MeshBuilder::add_yawed_box(const Eigen::Vector3f& centre, const Eigen::Vector3f& half,
                                    float yaw, uint16_t material) {
  const Eigen::Matrix3f r = Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  return add_oriented_box(centre, half, r, material);
}

uint32_t MeshBuilder::add_oriented_box(const Eigen::Vector3f& centre, const Eigen::Vector3f& half,
                                       const Eigen::Matrix3f& rotation, uint16_t material) {
  SKY_DEMAND((half.array() > 0.f).all());
  const auto first = static_cast<uint32_t>(mesh_.triangles.size());
  const auto base = static_cast<uint32_t>(mesh_.vertices.size());
  // Corner i has its x, y, z signs in bits 0, 1, 2.
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3f s((i & 1) ? 1.f : -1.f, (i & 2) ? 1.f : -1.f, (i & 4) ? 1.f : -1.f);
    mesh_.vertices.push_back(centre + rotation * s.cwiseProduct(half));
  }
  // Each quad is listed in cyclic order; its winding is then fixed against the centre, which is
  // valid for any convex solid and spares a hand-checked table.
  static constexpr std::array<std::array<uint32_t, 4>, 6> kQuads = {
      {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}}};
  for (const auto& q : kQuads) {
    const Eigen::Vector3f& a = mesh_.vertices[base + q[0]];
    const Eigen::Vector3f& b = mesh_.vertices[base + q[1]];
    const Eigen::Vector3f& c = mesh_.vertices[base + q[2]];
    const bool outward = (b - a).cross(c - a).dot(a - centre) > 0.f;
    if (outward) {
      add_triangle(base + q[0], base + q[1], base + q[2], material);
      add_triangle(base + q[0], base + q[2], base + q[3], material);
    } else {
      add_triangle(base + q[0], base + q[2], base + q[1], material);
      add_triangle(base + q[0], base + q[3], base + q[2], material);
    }
  }
  ++solids_;
  return first;
}

uint32_t MeshBuilder::add_ring_solid(const std::vector<std::vector<Eigen::Vector3f>>& rings,
                                     const Eigen::Vector3f& bottom, const Eigen::Vector3f& top,
                                     uint16_t material) {
  SKY_DEMAND(!rings.empty() && rings.front().size() >= 3);
  const auto first = static_cast<uint32_t>(mesh_.triangles.size());
  const auto n = static_cast<uint32_t>(rings.front().size());
  const auto base = static_cast<uint32_t>(mesh_.vertices.size());
  for (const auto& ring : rings) {
    SKY_DEMAND(ring.size() == n);
    mesh_.vertices.insert(mesh_.vertices.end(), ring.begin(), ring.end());
  }
  const auto nr = static_cast<uint32_t>(rings.size());
  const uint32_t pb = base + nr * n;
  const uint32_t pt = pb + 1;
  mesh_.vertices.push_back(bottom);
  mesh_.vertices.push_back(top);
  auto at = [&](uint32_t k, uint32_t j) { return base + k * n + (j % n); };
  for (uint32_t j = 0; j < n; ++j) add_triangle(pb, at(0, j + 1), at(0, j), material);
  for (uint32_t k = 0; k + 1 < nr; ++k) {
    for (uint32_t j = 0; j < n; ++j) {
      add_triangle(at(k, j), at(k, j + 1), at(k + 1, j + 1), material);
      add_triangle(at(k, j), at(k + 1, j + 1), at(k + 1, j), material);
    }
  }
  for (uint32_t j = 0; j < n; ++j) add_triangle(pt, at(nr - 1, j), at(nr - 1, j + 1), material);
  ++solids_;
  return first;
}

uint32_t MeshBuilder::add_prism(const Eigen::Vector3f& base, const Eigen::Vector3f& top,
                                float radius, int sides, uint16_t material) {
  SKY_DEMAND(sides >= 3 && radius > 0.f && (top - base).norm() > 0.f);
  const Eigen::Vector3f axis = (top - base).normalized();
  Eigen::Vector3f u, v;
  tangent_frame(axis, &u, &v);
  std::vector<std::vector<Eigen::Vector3f>> rings(2);
  for (int j = 0; j < sides; ++j) {
    const float a = kTwoPi * static_cast<float>(j) / static_cast<float>(sides);
    const Eigen::Vector3f d = radius * (std::cos(a) * u + std::sin(a) * v);
    rings[0].push_back(base + d);
    rings[1].push_back(top + d);
  }
  return add_ring_solid(rings, base, top, material);
}

uint32_t MeshBuilder::add_trunk(const TrunkShape& s, core::Rng& rng, uint16_t material) {
  SKY_DEMAND(s.rings >= 1 && s.sides >= 3 && s.length > 0.f && s.radius_base > 0.f &&
             s.radius_top > 0.f && s.roughness >= 0.f && s.roughness < 0.5f);
  const Eigen::Vector3f axis = s.axis.normalized();
  Eigen::Vector3f u, v;
  tangent_frame(axis, &u, &v);
  std::vector<std::vector<Eigen::Vector3f>> rings(s.rings + 1);
  Eigen::Vector3f drift = Eigen::Vector3f::Zero();
  Eigen::Vector3f first_centre, last_centre;
  for (int k = 0; k <= s.rings; ++k) {
    const float t = static_cast<float>(k) / static_cast<float>(s.rings);
    if (k > 0) {
      const float du = rng.normal();
      const float dv = rng.normal();
      drift += s.wobble * (du * u + dv * v);
    }
    const Eigen::Vector3f centre = s.base + t * s.length * axis + drift;
    const float r = (s.radius_base + t * (s.radius_top - s.radius_base)) *
                    (1.f + s.flare * std::exp(-30.f * t));
    for (int j = 0; j < s.sides; ++j) {
      const float a = kTwoPi * static_cast<float>(j) / static_cast<float>(s.sides);
      const float rj = r * (1.f + s.roughness * rng.uniform(-1.f, 1.f));
      rings[k].push_back(centre + rj * (std::cos(a) * u + std::sin(a) * v));
    }
    if (k == 0) first_centre = centre;
    last_centre = centre;
  }
  return add_ring_solid(rings, first_centre, last_centre, material);
}

uint32_t MeshBuilder::add_blob(const Eigen::Vector3f& centre, const Eigen::Vector3f& radii,
                               float lumpiness, core::Rng& rng, uint16_t material, int stacks,
                               int slices) {
  SKY_DEMAND(stacks >= 2 && slices >= 3 && (radii.array() > 0.f).all() && lumpiness >= 0.f &&
             lumpiness <= 0.4f);
  // A few low-frequency waves over the direction sphere; their amplitudes sum to at most
  // `lumpiness`, so the radius stays positive and the bumps too gentle to fold a triangle over.
  struct Wave {
    Eigen::Vector3f dir;
    float freq, phase, amp;
  };
  std::array<Wave, 4> waves;
  for (auto& w : waves) {
    Eigen::Vector3f d;
    for (int k = 0; k < 3; ++k) d[k] = rng.normal();
    w.dir = d.norm() < 1e-3f ? Eigen::Vector3f::UnitX() : d.normalized();
    w.freq = rng.uniform(1.5f, 3.5f);
    w.phase = rng.uniform(0.f, kTwoPi);
    w.amp = lumpiness * 0.25f * rng.uniform(0.5f, 1.f);
  }
  auto surface = [&](const Eigen::Vector3f& dir) {
    float s = 1.f;
    for (const auto& w : waves) s += w.amp * std::sin(w.freq * dir.dot(w.dir) + w.phase);
    return Eigen::Vector3f(centre + s * radii.cwiseProduct(dir));
  };
  std::vector<std::vector<Eigen::Vector3f>> rings;
  for (int i = 1; i < stacks; ++i) {
    // Latitude from the bottom pole (-pi/2) to the top (+pi/2).
    const float lat =
        -1.5707963f + 3.14159265f * static_cast<float>(i) / static_cast<float>(stacks);
    std::vector<Eigen::Vector3f> ring;
    for (int j = 0; j < slices; ++j) {
      const float lon = kTwoPi * static_cast<float>(j) / static_cast<float>(slices);
      ring.push_back(surface(Eigen::Vector3f(std::cos(lat) * std::cos(lon),
                                             std::cos(lat) * std::sin(lon), std::sin(lat))));
    }
    rings.push_back(std::move(ring));
  }
  return add_ring_solid(rings, surface(-Eigen::Vector3f::UnitZ()),
                        surface(Eigen::Vector3f::UnitZ()), material);
}

std::vector<uint32_t> label_solids(const CollisionMesh& mesh, uint32_t* count) {
  const size_t n = mesh.vertices.size();
  std::vector<uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  };
  std::vector<uint8_t> used(n, 0);
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      used[t[k]] = 1;
      // Linking to the smaller root keeps each root the component's lowest vertex index.
      const uint32_t a = find(t[k]);
      const uint32_t b = find(t[(k + 1) % 3]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<uint32_t> label(n, kNoSolid);
  uint32_t next = 0;
  for (uint32_t i = 0; i < n; ++i) {
    if (!used[i]) continue;
    const uint32_t r = find(i);
    if (label[r] == kNoSolid) label[r] = next++;
    label[i] = label[r];
  }
  if (count) *count = next;
  return label;
}

}  // namespace skytopia::scene::procedural
