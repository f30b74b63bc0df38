// Visual perturbations for the robustness study (paper Appendix, "Visual perturbations"): they
// change what the camera sees, never the scene's geometry.
//
//   eval::Perturber p(eval::Perturbation::kNoise, episode_seed);
//   p.apply(&frame, body_velocity);      // every observation, in place
//
// Illumination: one global gain and gamma per episode (drawn from the seed), as if the light had
// changed. Noise: additive Gaussian noise per pixel and channel, fresh every frame. Motion blur: a
// linear box kernel along the image-plane direction of the body's lateral and vertical motion, its
// length growing with speed, so a fast drone sees a smeared image.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string_view>

#include "engine/core/rng.h"
#include "engine/render/frame.h"

namespace skytopia::eval {

enum class Perturbation { kNone, kIllumination, kNoise, kBlur };

/// "none", "illumination", "noise" or "blur".
std::string_view perturbation_name(Perturbation p);
std::optional<Perturbation> parse_perturbation(std::string_view text);

struct PerturbationStrength {
  float gain_min = 0.4f, gain_max = 1.6f;    ///< illumination gain range
  float gamma_min = 0.7f, gamma_max = 1.4f;  ///< illumination gamma range
  float noise_sigma = 0.08f;                 ///< additive noise, in [0, 1] intensity units
  float blur_pixels_per_mps = 6.f;           ///< blur length per m/s of speed
  int blur_min_pixels = 5;                   ///< blur length at rest
};

class Perturber {
 public:
  Perturber(Perturbation kind, uint64_t seed, const PerturbationStrength& strength = {});
  Perturbation kind() const { return kind_; }
  /// Perturbs an RGB8 frame in place. `body_velocity` (FLU, m/s) sets the blur direction and
  /// length.
  void apply(render::Frame* frame, const Eigen::Vector3f& body_velocity);

 private:
  Perturbation kind_;
  core::Rng rng_;
  PerturbationStrength strength_;
  float gain_ = 1.f, gamma_ = 1.f;
};

}  // namespace skytopia::eval
