#include "engine/render/reference_renderer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace skytopia::render {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

// Real spherical harmonics up to degree 3 with the sign convention of the INRIA code, from their
// normalisation formulas.
double sh_basis(int index, const Vector3d& d) {
  const double x = d.x(), y = d.y(), z = d.z();
  const double k1 = std::sqrt(3.0 / (4.0 * kPi));
  switch (index) {
    case 0:
      return 0.5 / std::sqrt(kPi);
    case 1:
      return -k1 * y;
    case 2:
      return k1 * z;
    case 3:
      return -k1 * x;
    case 4:
      return 0.5 * std::sqrt(15.0 / kPi) * x * y;
    case 5:
      return -0.5 * std::sqrt(15.0 / kPi) * y * z;
    case 6:
      return 0.25 * std::sqrt(5.0 / kPi) * (2 * z * z - x * x - y * y);
    case 7:
      return -0.5 * std::sqrt(15.0 / kPi) * x * z;
    case 8:
      return 0.25 * std::sqrt(15.0 / kPi) * (x * x - y * y);
    case 9:
      return -0.25 * std::sqrt(35.0 / (2 * kPi)) * y * (3 * x * x - y * y);
    case 10:
      return 0.5 * std::sqrt(105.0 / kPi) * x * y * z;
    case 11:
      return -0.25 * std::sqrt(21.0 / (2 * kPi)) * y * (4 * z * z - x * x - y * y);
    case 12:
      return 0.25 * std::sqrt(7.0 / kPi) * z * (2 * z * z - 3 * x * x - 3 * y * y);
    case 13:
      return -0.25 * std::sqrt(21.0 / (2 * kPi)) * x * (4 * z * z - x * x - y * y);
    case 14:
      return 0.25 * std::sqrt(105.0 / kPi) * z * (x * x - y * y);
    case 15:
      return -0.25 * std::sqrt(35.0 / (2 * kPi)) * x * (x * x - 3 * y * y);
    default:
      return 0.0;
  }
}

struct Projected {
  size_t index;
  double depth;            // camera z in the cloud's units
  Eigen::Vector2d centre;  // pixels
  Eigen::Matrix2d conic;   // inverse of the dilated 2D covariance
  double opacity;
  Vector3d color;
  int tile_x0, tile_y0, tile_x1, tile_y1;  // [x0, x1) × [y0, y1)
};

}  // namespace

Frame render_reference(const scene::GaussianCloud& cloud, const scene::Transform& world_from_cloud,
                       const Camera& camera, const RenderOptions& options) {
  const Intrinsics& k = camera.intrinsics();
  const double s = world_from_cloud.scale;
  const Matrix3d rotation =
      world_from_cloud.rotation.cast<double>().normalized().toRotationMatrix();
  const Vector3d translation = world_from_cloud.translation.cast<double>();
  const Matrix3d cam_from_world = camera.world_from_camera().linear().cast<double>().transpose();
  const Vector3d centre = camera.position().cast<double>();
  const Vector3d centre_in_cloud = rotation.transpose() * (centre - translation) / s;
  const int tiles_x = (k.width + kTileSize - 1) / kTileSize;
  const int tiles_y = (k.height + kTileSize - 1) / kTileSize;

  std::vector<Projected> splats;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Vector3d mean = cloud.positions[i].cast<double>();
    const Vector3d world = s * rotation * mean + translation;
    const Vector3d t = cam_from_world * (world - centre);  // camera frame, world metres
    if (t.z() / s <= kNearZ) continue;                     // the near plane is in cloud units

    const Eigen::Vector4f& q = cloud.rotations[i];
    const Matrix3d r = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
    const Vector3d sigma = cloud.scales[i].cast<double>();
    const Matrix3d cov_world = s * s * rotation * r * sigma.cwiseAbs2().asDiagonal() *
                               r.transpose() * rotation.transpose();

    // The Jacobian of (fx·x/z, fy·y/z), taken at the point clamped to 1.3× the field of view.
    const double lim_x = kFrustumClamp * k.width / (2.0 * k.fx);
    const double lim_y = kFrustumClamp * k.height / (2.0 * k.fy);
    const double cx = std::clamp(t.x() / t.z(), -lim_x, lim_x) * t.z();
    const double cy = std::clamp(t.y() / t.z(), -lim_y, lim_y) * t.z();
    Eigen::Matrix<double, 2, 3> jac;
    jac << k.fx / t.z(), 0.0, -k.fx * cx / (t.z() * t.z()), 0.0, k.fy / t.z(),
        -k.fy * cy / (t.z() * t.z());
    Eigen::Matrix2d cov2 =
        jac * cam_from_world * cov_world * cam_from_world.transpose() * jac.transpose();
    cov2 += kDilation * Eigen::Matrix2d::Identity();
    const double det = cov2.determinant();
    if (det == 0.0) continue;

    const double mid = 0.5 * cov2.trace();
    const double lambda = mid + std::sqrt(std::max(0.1, mid * mid - det));
    const int radius = static_cast<int>(std::ceil(kExtentSigmas * std::sqrt(lambda)));
    const Eigen::Vector2d pix(k.fx * t.x() / t.z() + k.cx, k.fy * t.y() / t.z() + k.cy);
    auto tile_of = [](double v, int n) {
      return std::clamp(static_cast<int>(v / kTileSize), 0, n);
    };
    Projected p;
    p.tile_x0 = tile_of(pix.x() - radius, tiles_x);
    p.tile_y0 = tile_of(pix.y() - radius, tiles_y);
    p.tile_x1 = tile_of(pix.x() + radius + kTileSize - 1, tiles_x);
    p.tile_y1 = tile_of(pix.y() + radius + kTileSize - 1, tiles_y);
    if (p.tile_x1 <= p.tile_x0 || p.tile_y1 <= p.tile_y0) continue;

    const Vector3d dir = (mean - centre_in_cloud).normalized();
    Vector3d color = Vector3d::Constant(0.5);
    const float* sh = cloud.sh_of(i);
    for (int b = 0; b < scene::GaussianCloud::coeffs(cloud.sh_degree); ++b) {
      color += sh_basis(b, dir) * Vector3d(sh[b * 3], sh[b * 3 + 1], sh[b * 3 + 2]);
    }
    p.index = i;
    p.depth = t.z() / s;
    p.centre = pix;
    p.conic = cov2.inverse();
    p.opacity = cloud.opacities[i];
    p.color = color.cwiseMax(0.0);
    splats.push_back(p);
  }
  std::stable_sort(splats.begin(), splats.end(),
                   [](const Projected& a, const Projected& b) { return a.depth < b.depth; });

  Frame frame = Frame::sized(k.width, k.height, options.depth, options.alpha);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const int tx = u / kTileSize, ty = v / kTileSize;
      double trans = 1.0, depth = 0.0;
      Vector3d color = Vector3d::Zero();
      for (const Projected& p : splats) {
        if (tx < p.tile_x0 || tx >= p.tile_x1 || ty < p.tile_y0 || ty >= p.tile_y1) continue;
        const Eigen::Vector2d d = p.centre - Eigen::Vector2d(u, v);
        const double power = -0.5 * d.dot(p.conic * d);
        if (power > 0.0) continue;
        const double alpha = std::min(static_cast<double>(kMaxAlpha), p.opacity * std::exp(power));
        if (alpha < kMinAlpha) continue;
        if (trans * (1.0 - alpha) < kMinTransmittance) break;
        color += p.color * alpha * trans;
        depth += p.depth * alpha * trans;
        trans *= 1.0 - alpha;
      }
      color += trans * options.background.cast<double>();
      const size_t out = static_cast<size_t>(v) * k.width + u;
      for (int c = 0; c < 3; ++c) {
        frame.rgb[out * 3 + c] =
            static_cast<uint8_t>(std::lround(std::clamp(color[c], 0.0, 1.0) * 255.0));
      }
      const double a = 1.0 - trans;
      if (options.alpha) frame.alpha[out] = static_cast<float>(a);
      if (options.depth) frame.depth[out] = a > 1e-6 ? static_cast<float>(depth / a * s) : 0.f;
    }
  }
  return frame;
}

}  // namespace skytopia::render
