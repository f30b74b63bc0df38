// A 3D Gaussian Splatting scene as structure of arrays, with the INRIA activations already applied.
//
//   scene::GaussianCloud cloud = scene::read_gaussians("capture.ply");
//   for (size_t i = 0; i < cloud.size(); ++i) {
//     const Eigen::Vector3f& mean = cloud.positions[i];
//     const float* dc = cloud.sh_of(i);  // coefficient k of channel c at dc[k * 3 + c]
//   }
//
// Values are in their activated form: `scales` are standard deviations in metres (exp of the stored
// log-scale), `opacities` are in [0, 1] (sigmoid of the stored logit), `rotations` are unit
// quaternions stored w, x, y, z. SH coefficients follow the INRIA convention: colour = 0.5 +
// SH(dir), clamped at 0.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "engine/scene/aabb.h"

namespace skytopia::scene {

/// The zeroth-order SH basis constant: colour = 0.5 + kShC0 * dc.
inline constexpr float kShC0 = 0.28209479177387814f;

struct GaussianCloud {
  int sh_degree = 0;                       ///< 0..3
  std::vector<Eigen::Vector3f> positions;  ///< [n] means, world frame
  std::vector<Eigen::Vector3f> scales;     ///< [n] standard deviations along the local axes, metres
  std::vector<Eigen::Vector4f> rotations;  ///< [n] unit quaternions (w, x, y, z)
  std::vector<float> opacities;            ///< [n] in [0, 1]
  std::vector<float> sh;                   ///< [n][coeffs(sh_degree)][3], channel fastest

  /// Number of SH coefficients per colour channel for a degree: (d + 1)^2.
  static constexpr int coeffs(int degree) { return (degree + 1) * (degree + 1); }
  size_t size() const { return positions.size(); }
  int sh_stride() const { return coeffs(sh_degree) * 3; }
  const float* sh_of(size_t i) const { return sh.data() + i * sh_stride(); }
  float* sh_of(size_t i) { return sh.data() + i * sh_stride(); }

  /// Resizes every array to n Gaussians (new entries are zero).
  void resize(size_t n);
  /// True when every array has the length that size() and sh_degree imply.
  bool consistent() const;
  /// Box around the means.
  Aabb bounds() const;
  /// Appends all of `other`; both must have the same SH degree.
  void append(const GaussianCloud& other);
};

/// SH DC coefficient that makes a Gaussian show `rgb` (in [0, 1]) from every direction.
inline float rgb_to_sh_dc(float rgb) { return (rgb - 0.5f) / kShC0; }

}  // namespace skytopia::scene
