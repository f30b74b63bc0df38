#include "engine/scene/sdf.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "engine/core/error.h"

namespace skytopia::scene {

namespace {
constexpr char kMagic[8] = {'S', 'K', 'Y', 'S', 'D', 'F', '1', '\0'};
}

Sdf::Sdf(Eigen::Vector3f origin, float voxel, Eigen::Vector3i dims, std::vector<float> values)
    : origin_(std::move(origin)),
      voxel_(voxel),
      dims_(std::move(dims)),
      values_(std::move(values)) {
  SKY_DEMAND(voxel_ > 0.f);
  SKY_DEMAND(dims_.minCoeff() >= 2);
  SKY_DEMAND(values_.size() == static_cast<size_t>(dims_.x()) * dims_.y() * dims_.z());
}

Aabb Sdf::box() const {
  return {origin_, origin_ + voxel_ * (dims_ - Eigen::Vector3i::Ones()).cast<float>()};
}

float Sdf::value(const Eigen::Vector3f& p) const { return value_and_gradient(p, nullptr); }

Eigen::Vector3f Sdf::gradient(const Eigen::Vector3f& p) const {
  Eigen::Vector3f g;
  value_and_gradient(p, &g);
  return g;
}

float Sdf::value_and_gradient(const Eigen::Vector3f& p, Eigen::Vector3f* gradient) const {
  SKY_DEMAND(!empty());
  const Aabb b = box();
  const Eigen::Vector3f q = p.cwiseMax(b.min).cwiseMin(b.max);
  const float outside = (p - q).norm();
  const Eigen::Vector3f g = (q - origin_) / voxel_;
  int c[3];
  float t[3];
  for (int a = 0; a < 3; ++a) {
    c[a] = std::clamp(static_cast<int>(std::floor(g[a])), 0, dims_[a] - 2);
    t[a] = std::clamp(g[a] - static_cast<float>(c[a]), 0.f, 1.f);
  }
  float v[2][2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) v[dz][dy][dx] = at(c[0] + dx, c[1] + dy, c[2] + dz);
  const float tx = t[0], ty = t[1], tz = t[2];
  // Interpolate along x, then y, then z; the partial derivatives fall out of the same terms.
  float vy[2][2], dvx[2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy) {
      vy[dz][dy] = v[dz][dy][0] + tx * (v[dz][dy][1] - v[dz][dy][0]);
      dvx[dz][dy] = v[dz][dy][1] - v[dz][dy][0];
    }
  float vz[2], dx[2], dy[2];
  for (int dz = 0; dz < 2; ++dz) {
    vz[dz] = vy[dz][0] + ty * (vy[dz][1] - vy[dz][0]);
    dx[dz] = dvx[dz][0] + ty * (dvx[dz][1] - dvx[dz][0]);
    dy[dz] = vy[dz][1] - vy[dz][0];
  }
  const float value = vz[0] + tz * (vz[1] - vz[0]);
  if (gradient) {
    *gradient =
        Eigen::Vector3f(dx[0] + tz * (dx[1] - dx[0]), dy[0] + tz * (dy[1] - dy[0]), vz[1] - vz[0]) /
        voxel_;
    if (outside > 0.f) *gradient = (p - q) / outside;
  }
  return value + outside;
}

void Sdf::save(const std::string& path) const {
  SKY_DEMAND(!empty());
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw core::InputError(path, "cannot write the SDF cache");
    out.write(kMagic, sizeof kMagic);
    const int32_t d[3] = {dims_.x(), dims_.y(), dims_.z()};
    const float o[4] = {origin_.x(), origin_.y(), origin_.z(), voxel_};
    out.write(reinterpret_cast<const char*>(d), sizeof d);
    out.write(reinterpret_cast<const char*>(o), sizeof o);
    out.write(reinterpret_cast<const char*>(values_.data()),
              static_cast<std::streamsize>(values_.size() * sizeof(float)));
    if (!out) throw core::InputError(path, "writing the SDF cache failed");
  }
  std::filesystem::rename(tmp, path);
}

Sdf Sdf::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError(path, "cannot open the SDF cache");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<uint64_t>(in.tellg());
  in.seekg(0);
  constexpr uint64_t kHeader = sizeof kMagic + 3 * sizeof(int32_t) + 4 * sizeof(float);
  if (size < kHeader)
    throw core::InputError(path, "SDF cache is truncated (" + std::to_string(size) + " bytes)");
  char magic[8];
  int32_t d[3];
  float o[4];
  in.read(magic, sizeof magic);
  in.read(reinterpret_cast<char*>(d), sizeof d);
  in.read(reinterpret_cast<char*>(o), sizeof o);
  if (std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    throw core::InputError(path, "not a Skytopia SDF cache");
  if (d[0] < 2 || d[1] < 2 || d[2] < 2 || d[0] > 100000 || d[1] > 100000 || d[2] > 100000)
    throw core::InputError(path, "SDF cache has invalid dimensions");
  const uint64_t n = static_cast<uint64_t>(d[0]) * d[1] * d[2];
  if (size != kHeader + n * sizeof(float))
    throw core::InputError(path, "SDF cache size does not match its " + std::to_string(d[0]) + "x" +
                                     std::to_string(d[1]) + "x" + std::to_string(d[2]) + " grid");
  if (!(o[3] > 0.f) || !std::isfinite(o[0]) || !std::isfinite(o[1]) || !std::isfinite(o[2]) ||
      !std::isfinite(o[3]))
    throw core::InputError(path, "SDF cache has an invalid origin or voxel size");
  std::vector<float> values(n);
  in.read(reinterpret_cast<char*>(values.data()), static_cast<std::streamsize>(n * sizeof(float)));
  if (!in) throw core::InputError(path, "reading the SDF cache failed");
  for (float v : values)
    if (!std::isfinite(v)) throw core::InputError(path, "SDF cache holds a non-finite value");
  return Sdf({o[0], o[1], o[2]}, o[3], {d[0], d[1], d[2]}, std::move(values));
}

}  // namespace skytopia::scene

namespace skytopia::scene {

BandClearance band_clearance(const Sdf& sdf, const Aabb& bounds, float z_min, float z_max) {
  SKY_DEMAND(!sdf.empty());
  const float h = sdf.voxel();
  const Eigen::Vector3i& d = sdf.dims();
  const auto first = [&](float v, float o) { return static_cast<int>(std::ceil((v - o) / h)); };
  const auto last = [&](float v, float o) { return static_cast<int>(std::floor((v - o) / h)); };
  const Eigen::Vector3f& o = sdf.origin();
  BandClearance b;
  b.cell = h;
  b.i0 = std::max(0, first(bounds.min.x(), o.x()));
  b.j0 = std::max(0, first(bounds.min.y(), o.y()));
  const int i1 = std::min(d.x() - 1, last(bounds.max.x(), o.x()));
  const int j1 = std::min(d.y() - 1, last(bounds.max.y(), o.y()));
  const int k0 = std::max(0, first(z_min, o.z())), k1 = std::min(d.z() - 1, last(z_max, o.z()));
  b.nx = std::max(0, i1 - b.i0 + 1);
  b.ny = std::max(0, j1 - b.j0 + 1);
  b.origin = sdf.node(b.i0, b.j0, 0).head<2>();
  b.band_has_nodes = k0 <= k1;
  b.clearance.assign(static_cast<size_t>(b.nx) * static_cast<size_t>(b.ny), 0.f);
  if (!b.band_has_nodes) return b;
  for (int j = 0; j < b.ny; ++j)
    for (int i = 0; i < b.nx; ++i) {
      float c = sdf.at(b.i0 + i, b.j0 + j, k0);
      for (int k = k0 + 1; k <= k1; ++k) c = std::min(c, sdf.at(b.i0 + i, b.j0 + j, k));
      b.clearance[static_cast<size_t>(j) * b.nx + i] = c;
    }
  return b;
}

double navigable_area(const Sdf& sdf, const Aabb& bounds, float z_min, float z_max,
                      float clearance) {
  const BandClearance b = band_clearance(sdf, bounds, z_min, z_max);
  if (!b.band_has_nodes) return 0.0;
  const size_t free = static_cast<size_t>(std::count_if(b.clearance.begin(), b.clearance.end(),
                                                        [&](float c) { return c >= clearance; }));
  return static_cast<double>(free) * b.cell * b.cell;
}

}  // namespace skytopia::scene
