#include "engine/eval/perturbation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace skytopia::eval {

std::string_view perturbation_name(Perturbation p) {
  switch (p) {
    case Perturbation::kNone:
      return "none";
    case Perturbation::kIllumination:
      return "illumination";
    case Perturbation::kNoise:
      return "noise";
    case Perturbation::kBlur:
      return "blur";
  }
  return "none";
}

std::optional<Perturbation> parse_perturbation(std::string_view text) {
  for (Perturbation p : {Perturbation::kNone, Perturbation::kIllumination, Perturbation::kNoise,
                         Perturbation::kBlur})
    if (text == perturbation_name(p)) return p;
  return std::nullopt;
}

Perturber::Perturber(Perturbation kind, uint64_t seed, const PerturbationStrength& strength)
    : kind_(kind), rng_(seed), strength_(strength) {
  if (kind_ == Perturbation::kIllumination) {
    gain_ = rng_.uniform(strength_.gain_min, strength_.gain_max);
    gamma_ = rng_.uniform(strength_.gamma_min, strength_.gamma_max);
  }
}

namespace {

void illuminate(render::Frame* f, float gain, float gamma) {
  std::array<uint8_t, 256> lut;
  for (int v = 0; v < 256; ++v)
    lut[static_cast<size_t>(v)] = render::to_byte(gain * std::pow(v / 255.f, gamma));
  for (uint8_t& c : f->rgb) c = lut[c];
}

void add_noise(render::Frame* f, float sigma, core::Rng* rng) {
  for (uint8_t& c : f->rgb) c = render::to_byte(c / 255.f + sigma * rng->normal());
}

// A box kernel of `length` taps along (dx, dy) (unit), sampled with bilinear weights and clamped
// at the borders.
void blur(render::Frame* f, float dx, float dy, int length) {
  const std::vector<uint8_t> src = f->rgb;
  const int w = f->width, h = f->height;
  const auto sample = [&](float x, float y, int c) {
    x = std::clamp(x, 0.f, static_cast<float>(w - 1));
    y = std::clamp(y, 0.f, static_cast<float>(h - 1));
    const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
    const float fx = x - x0, fy = y - y0;
    const auto at = [&](int xx, int yy) {
      return static_cast<float>(src[(static_cast<size_t>(yy) * w + xx) * 3 + c]);
    };
    return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x1, y0)) +
           fy * ((1 - fx) * at(x0, y1) + fx * at(x1, y1));
  };
  const float half = 0.5f * static_cast<float>(length - 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        float sum = 0.f;
        for (int t = 0; t < length; ++t) {
          const float o = static_cast<float>(t) - half;
          sum += sample(static_cast<float>(x) + o * dx, static_cast<float>(y) + o * dy, c);
        }
        f->rgb[(static_cast<size_t>(y) * w + x) * 3 + c] = render::to_byte(sum / length / 255.f);
      }
}

}  // namespace

void Perturber::apply(render::Frame* frame, const Eigen::Vector3f& body_velocity) {
  switch (kind_) {
    case Perturbation::kNone:
      return;
    case Perturbation::kIllumination:
      illuminate(frame, gain_, gamma_);
      return;
    case Perturbation::kNoise:
      add_noise(frame, strength_.noise_sigma, &rng_);
      return;
    case Perturbation::kBlur: {
      // Image motion of a sideways (body +y, image -u) or vertical (body +z, image -v) move; a pure
      // forward move smears radially, approximated here by the horizontal direction.
      Eigen::Vector2f d(-body_velocity.y(), -body_velocity.z());
      if (d.norm() < 1e-3f) d = {1.f, 0.f};
      d.normalize();
      const float speed = body_velocity.norm();
      const int length = strength_.blur_min_pixels +
                         static_cast<int>(std::lround(strength_.blur_pixels_per_mps * speed));
      blur(frame, d.x(), d.y(), length);
      return;
    }
  }
}

}  // namespace skytopia::eval
