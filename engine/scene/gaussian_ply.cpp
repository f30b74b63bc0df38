#include "engine/scene/gaussian_ply.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "engine/core/error.h"
#include "engine/scene/gaussian_io.h"
#include "engine/scene/ply_format.h"

namespace skytopia::scene {
namespace {

using core::InputError;

// Stored opacities are logits; this keeps logit(0) and logit(1) finite, and sigmoid of the clamped
// logit still rounds to within 1e-7 of the original in float.
constexpr double kOpacityClamp = 1e-7;

// Property names in INRIA's file order. Column layout: x y z [nx ny nz] f_dc_0..2 f_rest_*
// opacity scale_0..2 rot_0..3.
std::vector<std::string> inria_properties(int sh_degree, bool with_normals) {
  std::vector<std::string> names = {"x", "y", "z"};
  if (with_normals) names.insert(names.end(), {"nx", "ny", "nz"});
  names.insert(names.end(), {"f_dc_0", "f_dc_1", "f_dc_2"});
  const int rest = 3 * (GaussianCloud::coeffs(sh_degree) - 1);
  for (int i = 0; i < rest; ++i) names.push_back("f_rest_" + std::to_string(i));
  names.insert(names.end(),
               {"opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"});
  return names;
}

int sh_degree_of(const PlyElement& vertex, const std::string& path) {
  const size_t rest =
      std::count_if(vertex.properties.begin(), vertex.properties.end(),
                    [](const PlyProperty& p) { return p.name.starts_with("f_rest_"); });
  for (int degree = 0; degree <= 3; ++degree) {
    if (rest == 3 * static_cast<size_t>(GaussianCloud::coeffs(degree) - 1)) return degree;
  }
  throw InputError(path, "has " + std::to_string(rest) +
                             " f_rest properties, expected 0, 9, 24 or 45 (SH degree 0 to 3)");
}

}  // namespace

GaussianCloud read_gaussian_ply(const std::string& path) {
  PlyReader ply(path);
  const PlyElement& vertex = ply.element("vertex");
  GaussianCloud cloud;
  cloud.sh_degree = sh_degree_of(vertex, path);
  const std::vector<std::string> names = inria_properties(cloud.sh_degree, false);
  // Columns of `names`, fixed by inria_properties.
  const int k_count = GaussianCloud::coeffs(cloud.sh_degree);
  const int rest0 = 6;
  const int opacity = rest0 + 3 * (k_count - 1);
  const int scale0 = opacity + 1;
  const int rot0 = scale0 + 3;

  // The header check has bounded vertex.count by the file's size, so this allocation is safe.
  cloud.resize(vertex.count);
  ply.read_scalars("vertex", names, [&](uint64_t i, const double* v) {
    for (size_t j = 0; j < names.size(); ++j) {
      if (!std::isfinite(v[j])) {
        throw InputError(path, "vertex " + std::to_string(i) + " property '" + names[j] + "' is " +
                                   (std::isnan(v[j]) ? "NaN" : "infinite"));
      }
    }
    cloud.positions[i] = Eigen::Vector3d(v[0], v[1], v[2]).cast<float>();
    float* sh = cloud.sh_of(i);
    for (int c = 0; c < 3; ++c) {
      sh[c] = static_cast<float>(v[3 + c]);
      // Disk order is channel-major (all coefficients of red, then green, then blue); memory order
      // is coefficient-major with the channel fastest.
      for (int k = 1; k < k_count; ++k) {
        sh[k * 3 + c] = static_cast<float>(v[rest0 + c * (k_count - 1) + (k - 1)]);
      }
    }
    cloud.opacities[i] = 1.f / (1.f + std::exp(-static_cast<float>(v[opacity])));
    for (int a = 0; a < 3; ++a) {
      const float s = std::exp(static_cast<float>(v[scale0 + a]));
      if (!std::isfinite(s)) {
        throw InputError(path, "vertex " + std::to_string(i) + " property '" + names[scale0 + a] +
                                   "' = " + std::to_string(v[scale0 + a]) +
                                   " overflows exp (a log-scale is expected)");
      }
      cloud.scales[i][a] = s;
    }
    const Eigen::Vector4d q(v[rot0], v[rot0 + 1], v[rot0 + 2], v[rot0 + 3]);
    const double norm = q.norm();
    if (norm == 0.0) {
      throw InputError(path, "vertex " + std::to_string(i) + " has a zero-length rotation");
    }
    cloud.rotations[i] = (q / norm).cast<float>();
  });
  return cloud;
}

void write_gaussian_ply(const GaussianCloud& cloud, const std::string& path) {
  SKY_DEMAND(cloud.consistent());
  const std::vector<std::string> names = inria_properties(cloud.sh_degree, true);
  std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(cloud.size()) + "\n";
  for (const auto& name : names) header += "property float " + name + "\n";
  header += "end_header\n";

  std::vector<char> bytes;
  core::reserve_huge_pages(&bytes, header.size() + cloud.size() * names.size() * sizeof(float));
  bytes.insert(bytes.end(), header.begin(), header.end());
  const int k_count = GaussianCloud::coeffs(cloud.sh_degree);
  for (size_t i = 0; i < cloud.size(); ++i) {
    for (int a = 0; a < 3; ++a) append_le(&bytes, cloud.positions[i][a]);
    for (int a = 0; a < 3; ++a) append_le(&bytes, 0.f);  // INRIA writes zero normals
    const float* sh = cloud.sh_of(i);
    for (int c = 0; c < 3; ++c) append_le(&bytes, sh[c]);
    for (int c = 0; c < 3; ++c) {
      for (int k = 1; k < k_count; ++k) append_le(&bytes, sh[k * 3 + c]);
    }
    const double o = std::clamp<double>(cloud.opacities[i], kOpacityClamp, 1.0 - kOpacityClamp);
    append_le(&bytes, static_cast<float>(std::log(o / (1.0 - o))));
    for (int a = 0; a < 3; ++a) {
      // A zero scale would become -inf; the smallest normal float keeps it finite and still reads
      // back as (nearly) zero.
      append_le(&bytes, std::log(std::max(cloud.scales[i][a], std::numeric_limits<float>::min())));
    }
    for (int a = 0; a < 4; ++a) append_le(&bytes, cloud.rotations[i][a]);
  }
  write_file_bytes(path, bytes);
}

}  // namespace skytopia::scene
