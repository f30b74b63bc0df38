#include "engine/scene/splat_reader.h"

#include <Eigen/Core>
#include <bit>
#include <cmath>
#include <cstring>
#include <vector>

#include "engine/core/error.h"
#include "engine/scene/gaussian_io.h"
#include "engine/scene/ply_format.h"

namespace skytopia::scene {
namespace {

using core::InputError;

float load_f32_le(const char* p) {
  uint32_t bits;
  std::memcpy(&bits, p, sizeof(bits));
  if constexpr (std::endian::native == std::endian::big) bits = __builtin_bswap32(bits);
  return std::bit_cast<float>(bits);
}

}  // namespace

GaussianCloud read_splat(const std::string& path) {
  const std::vector<char> bytes = read_file_bytes(path);
  if (bytes.size() % kSplatBytes != 0) {
    throw InputError(path, "size " + std::to_string(bytes.size()) +
                               " bytes is not a multiple of 32 (one .splat record)");
  }
  const size_t n = bytes.size() / kSplatBytes;
  GaussianCloud cloud;
  cloud.sh_degree = 0;
  cloud.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const char* rec = bytes.data() + i * kSplatBytes;
    float f[6];
    for (int a = 0; a < 6; ++a) {
      f[a] = load_f32_le(rec + 4 * a);
      if (!std::isfinite(f[a])) {
        static constexpr const char* kFields[] = {"position x", "position y", "position z",
                                                  "scale x",    "scale y",    "scale z"};
        throw InputError(path, "splat " + std::to_string(i) + " " + kFields[a] + " is " +
                                   (std::isnan(f[a]) ? "NaN" : "infinite"));
      }
    }
    cloud.positions[i] = {f[0], f[1], f[2]};
    cloud.scales[i] = {f[3], f[4], f[5]};

    const auto* rgba = reinterpret_cast<const unsigned char*>(rec + 24);
    float* dc = cloud.sh_of(i);
    for (int c = 0; c < 3; ++c) dc[c] = rgb_to_sh_dc(rgba[c] / 255.f);
    cloud.opacities[i] = rgba[3] / 255.f;

    const auto* rot = reinterpret_cast<const unsigned char*>(rec + 28);
    const Eigen::Vector4f q((rot[0] - 128.f) / 128.f, (rot[1] - 128.f) / 128.f,
                            (rot[2] - 128.f) / 128.f, (rot[3] - 128.f) / 128.f);
    const float norm = q.norm();
    if (norm == 0.f) {
      throw InputError(path, "splat " + std::to_string(i) + " has a zero-length rotation");
    }
    cloud.rotations[i] = q / norm;
  }
  return cloud;
}

}  // namespace skytopia::scene
