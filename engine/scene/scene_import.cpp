#include "engine/scene/scene_import.h"

#include <algorithm>
#include <filesystem>

#include "engine/core/error.h"
#include "engine/scene/gaussian_io.h"
#include "engine/scene/mesh_io.h"
#include "engine/scene/sdf_builder.h"

namespace skytopia::scene {

namespace {

// Captures carry floaters far outside the real scene; robust percentiles ignore them.
constexpr double kLowQuantile = 0.02, kHighQuantile = 0.98;
constexpr float kMinHeight = 3.f;       // headroom above the floor estimate, metres
constexpr float kBodyClearance = 0.1f;  // the drone's body radius

float quantile(std::vector<float> v, double q) {
  SKY_DEMAND(!v.empty());
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

Eigen::Quaternionf up_axis_rotation(const std::string& up) {
  std::string axis = up;
  float sign = 1.f;
  if (!axis.empty() && (axis[0] == '+' || axis[0] == '-')) {
    sign = axis[0] == '-' ? -1.f : 1.f;
    axis = axis.substr(1);
  }
  Eigen::Vector3f u;
  if (axis == "x")
    u = Eigen::Vector3f::UnitX();
  else if (axis == "y")
    u = Eigen::Vector3f::UnitY();
  else if (axis == "z")
    u = Eigen::Vector3f::UnitZ();
  else
    throw core::InputError("--up " + up, "expected one of x, y, z with an optional + or - sign");
  return Eigen::Quaternionf::FromTwoVectors(sign * u, Eigen::Vector3f::UnitZ());
}

GaussianCloud transform_cloud(const GaussianCloud& cloud, const Transform& t) {
  GaussianCloud out = cloud;
  const Eigen::Quaternionf r = t.rotation.normalized();
  for (size_t i = 0; i < out.size(); ++i) {
    out.positions[i] = t.apply(cloud.positions[i]);
    out.scales[i] = cloud.scales[i] * t.scale;
    const Eigen::Vector4f& q = cloud.rotations[i];
    const Eigen::Quaternionf w = r * Eigen::Quaternionf(q[0], q[1], q[2], q[3]);
    out.rotations[i] = {w.w(), w.x(), w.y(), w.z()};
  }
  return out;
}

Scene import_capture(const std::string& capture_path, const ImportOptions& o) {
  if (!(o.scale >= 0.f) || !std::isfinite(o.scale))
    throw core::InputError("--scale", "must be a positive number (or 0 for automatic)");
  Scene s;
  s.gaussians = read_gaussians(capture_path);
  if (s.gaussians.size() == 0) throw core::InputError(capture_path, "holds no Gaussians");

  // Rotate and scale first, then centre from robust statistics of the rotated cloud.
  Transform t;
  t.rotation = up_axis_rotation(o.up);
  t.scale = 1.f;
  std::vector<float> xs, ys, zs;
  xs.reserve(s.gaussians.size());
  ys.reserve(s.gaussians.size());
  zs.reserve(s.gaussians.size());
  for (const auto& p : s.gaussians.positions) {
    const Eigen::Vector3f w = t.apply(p);
    xs.push_back(w.x());
    ys.push_back(w.y());
    zs.push_back(w.z());
  }
  Eigen::Vector3f lo(quantile(xs, kLowQuantile), quantile(ys, kLowQuantile),
                     quantile(zs, kLowQuantile));
  Eigen::Vector3f hi(quantile(xs, kHighQuantile), quantile(ys, kHighQuantile),
                     quantile(zs, kHighQuantile));
  t.scale = o.scale;
  if (t.scale == 0.f) {
    const float extent = std::max(hi.x() - lo.x(), hi.y() - lo.y());
    t.scale = extent >= kAutoScaleMin && extent <= kAutoScaleMax ? 1.f
              : extent > 0.f                                     ? kAutoScaleTarget / extent
                                                                 : 1.f;
  }
  lo *= t.scale;  // the rotation is applied already; scaling about the origin commutes with it
  hi *= t.scale;
  t.translation = Eigen::Vector3f(-0.5f * (lo.x() + hi.x()), -0.5f * (lo.y() + hi.y()), -lo.z());

  s.spec.id = o.id.empty() ? std::filesystem::path(capture_path).stem().string() : o.id;
  s.spec.family = "capture";
  s.spec.split = "none";
  s.spec.source = std::filesystem::absolute(capture_path).string();
  s.spec.transform = t;
  const Eigen::Vector3f half = 0.5f * (hi - lo);
  s.spec.bounds = {Eigen::Vector3f(-half.x(), -half.y(), 0.f),
                   Eigen::Vector3f(half.x(), half.y(), std::max(hi.z() - lo.z(), kMinHeight))};
  s.spec.flight_z_min = std::min(0.8f, 0.3f * s.spec.bounds.max.z());
  s.spec.flight_z_max = std::min(2.0f, s.spec.bounds.max.z() - 0.3f);
  s.spec.gaussian_count = s.gaussians.size();
  s.spec.sh_degree = s.gaussians.sh_degree;

  SdfOptions sdf_options;
  sdf_options.threads = o.threads;
  if (!o.mesh_path.empty()) {
    s.mesh = read_mesh(o.mesh_path);
    for (auto& v : s.mesh.vertices) v = t.apply(v);
    s.spec.triangle_count = s.mesh.triangle_count();
    s.spec.sdf_source = "mesh";
    s.sdf = sdf_from_mesh(s.mesh, sdf_region(s.spec.bounds, s.spec.flight_z_max), sdf_options);
  } else {
    s.spec.sdf_source = "gaussians";
    s.sdf = sdf_from_gaussians(transform_cloud(s.gaussians, t),
                               sdf_region(s.spec.bounds, s.spec.flight_z_max), sdf_options);
  }
  s.spec.sdf_voxel = s.sdf.voxel();
  s.spec.navigable_area_m2 = navigable_area(s.sdf, s.spec.bounds, s.spec.flight_z_min,
                                            s.spec.flight_z_max, kBodyClearance);
  return s;
}

}  // namespace skytopia::scene
