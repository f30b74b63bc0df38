#include "engine/scene/procedural/sky.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/core/rng.h"
#include "engine/scene/procedural/texture.h"

namespace skytopia::scene::procedural {
namespace {

using Eigen::Vector3f;

constexpr uint64_t kSkySalt = 0x5C1E5;
constexpr int kDomeGaussians = 14000;
constexpr float kPi = std::numbers::pi_v<float>;

// One flat, opaque Gaussian at `p` facing `centre`, of tangential deviation `sigma`.
void add_facing(GaussianCloud* c, const Vector3f& p, const Vector3f& centre, float sigma,
                const Vector3f& rgb) {
  const Vector3f n = (centre - p).normalized();
  const Eigen::Quaternionf q = Eigen::Quaternionf::FromTwoVectors(Vector3f::UnitZ(), n);
  const size_t i = c->size();
  c->resize(i + 1);
  c->positions[i] = p;
  c->scales[i] = {sigma, sigma, 0.05f * sigma};
  c->rotations[i] = {q.w(), q.x(), q.y(), q.z()};
  c->opacities[i] = 1.f;
  float* dc = c->sh_of(i);
  for (int ch = 0; ch < 3; ++ch) dc[ch] = rgb_to_sh_dc(std::clamp(rgb[ch], 0.f, 1.f));
}

struct SkyColours {
  Vector3f horizon{0.78f, 0.83f, 0.88f};
  Vector3f zenith{0.30f, 0.50f, 0.80f};
  Vector3f cloud{0.95f, 0.95f, 0.97f};
};

// The colour of the sky in unit direction `d`.
Vector3f sky_colour(const Vector3f& d, const SkyColours& c, const Lighting& light, uint32_t seed,
                    float cloudiness) {
  const float up = std::max(0.f, d.z());
  Vector3f rgb = c.horizon + (c.zenith - c.horizon) * std::pow(up, 0.6f);
  const float sun = std::max(0.f, d.dot(light.to_light));
  rgb += Vector3f(1.f, 0.95f, 0.85f) * (0.35f * std::pow(sun, 24.f) + 0.12f * std::pow(sun, 4.f));
  // Clouds: noise on the direction, flattened towards the horizon as real cloud decks look.
  const Vector3f q(3.f * d.x() / (0.3f + up), 3.f * d.y() / (0.3f + up), 0.f);
  const float n = 0.6f * value_noise(q, seed) + 0.4f * value_noise(2.7f * q, seed + 1u);
  const float cover = smoothstep(1.f - cloudiness, 1.05f - 0.6f * cloudiness, n) * (up > 0.f);
  const Vector3f cloud = c.cloud * (0.82f + 0.18f * up + 0.1f * sun);
  return rgb + cover * (cloud - rgb);
}

void add_dome(GaussianCloud* c, const Vector3f& centre, float radius, const Lighting& light,
              core::Rng& rng) {
  const SkyColours colours;
  const uint32_t seed = static_cast<uint32_t>(rng.next());
  const float cloudiness = rng.uniform(0.25f, 0.6f);
  // A Fibonacci spiral over the upper hemisphere and a band below the horizon: even spacing.
  const float spacing = radius * std::sqrt(2.4f * kPi / kDomeGaussians);
  const float golden = kPi * (3.f - std::sqrt(5.f));
  for (int k = 0; k < kDomeGaussians; ++k) {
    const float z = 1.f - 1.2f * (static_cast<float>(k) + 0.5f) / kDomeGaussians;  // to -0.2
    const float r = std::sqrt(std::max(0.f, 1.f - z * z));
    const Vector3f d(r * std::cos(golden * k), r * std::sin(golden * k), z);
    add_facing(c, centre + radius * d, centre, 0.9f * spacing,
               sky_colour(d, colours, light, seed, cloudiness));
  }
}

// Distant silhouettes on a vertical cylinder: buildings in blocks, or a ragged tree line.
void add_horizon(GaussianCloud* c, const Vector3f& centre, float radius, Family family,
                 core::Rng& rng) {
  const SkyColours colours;
  const bool urban = family == Family::kUrban;
  const float sigma = 0.012f * radius;
  const int columns = static_cast<int>(2.f * kPi * radius / sigma);
  const uint32_t seed = static_cast<uint32_t>(rng.next());
  float block_height = 0.f;
  Vector3f block_colour = Vector3f::Zero();
  int block_left = 0;
  for (int k = 0; k < columns; ++k) {
    const float a = 2.f * kPi * static_cast<float>(k) / columns;
    const Vector3f dir(std::cos(a), std::sin(a), 0.f);
    float height = 0.f;
    Vector3f rgb;
    if (urban) {
      if (block_left-- <= 0) {
        block_left = rng.integer(8, 40);
        block_height = rng.uniform(0.08f, 0.3f) * radius;
        const float grey = rng.uniform(0.45f, 0.7f);
        block_colour = Vector3f(grey, grey * 0.98f, grey * 0.95f);
      }
      height = block_height;
      rgb = block_colour;
    } else {
      height = radius * (0.1f + 0.08f * value_noise(Vector3f(12.f * a, 0.f, 0.f), seed) +
                         0.03f * value_noise(Vector3f(60.f * a, 0.f, 0.f), seed + 1u));
      rgb = Vector3f(0.16f, 0.25f, 0.14f);
    }
    for (float z = -0.05f * radius; z < height; z += sigma) {
      // Aerial perspective: far things take on the horizon's colour, the lower parts most.
      const float haze = 0.55f + 0.15f * (1.f - std::clamp(z / (0.3f * radius), 0.f, 1.f));
      add_facing(c, centre + radius * dir + Vector3f(0.f, 0.f, z), centre, sigma,
                 rgb + haze * (colours.horizon - rgb));
    }
  }
}

}  // namespace

float sky_radius(const Aabb& bounds) {
  const Vector3f size = bounds.size();
  return std::max(80.f, 1.5f * std::hypot(size.x(), size.y()));
}

GaussianCloud sky_gaussians(const Aabb& bounds, Family family, const Lighting& light,
                            uint64_t seed) {
  GaussianCloud c;
  c.sh_degree = 0;
  core::Rng rng = core::Rng(seed).fork(kSkySalt);
  const float radius = sky_radius(bounds);
  const Vector3f centre(bounds.center().x(), bounds.center().y(), bounds.min.z());
  add_dome(&c, centre, radius, light, rng);
  add_horizon(&c, centre, 0.8f * radius, family, rng);
  return c;
}

}  // namespace skytopia::scene::procedural
