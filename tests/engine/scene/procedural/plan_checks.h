// Checks every procedural family must pass, shared by the family tests.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/core/rng.h"
#include "engine/scene/procedural/navigable.h"
#include "engine/scene/procedural/procedural.h"
#include "tests/engine/scene/procedural/mesh_checks.h"

namespace skytopia::scene::procedural::testing {

struct FamilyLimits {
  Eigen::Vector2f min_size, max_size;  ///< bounds extent in x, y (either orientation)
  float min_height, max_height;        ///< bounds extent in z
  double min_area, max_area;           ///< navigable area, m^2
};

/// The cells of the largest 4-connected free region (indices into r.free); `*total` receives the
/// number of free cells.
inline std::vector<size_t> largest_region(const NavigableRaster& r, size_t* total) {
  std::vector<uint8_t> seen(r.free.size(), 0);
  std::vector<size_t> best, region, stack;
  *total = 0;
  for (size_t s = 0; s < r.free.size(); ++s) {
    if (!r.free[s] || seen[s]) continue;
    region.clear();
    stack.assign(1, s);
    seen[s] = 1;
    while (!stack.empty()) {
      const size_t c = stack.back();
      stack.pop_back();
      region.push_back(c);
      const int i = static_cast<int>(c % r.nx), j = static_cast<int>(c / r.nx);
      const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int ni = i + di[k], nj = j + dj[k];
        if (ni < 0 || nj < 0 || ni >= r.nx || nj >= r.ny) continue;
        const size_t n = static_cast<size_t>(nj) * r.nx + ni;
        if (r.free[n] && !seen[n]) {
          seen[n] = 1;
          stack.push_back(n);
        }
      }
    }
    *total += region.size();
    if (region.size() > best.size()) best.swap(region);
  }
  return best;
}

/// Fraction of the free cells in the largest 4-connected region: near 1 when every free place can
/// be reached from every other.
inline double connected_fraction(const NavigableRaster& r) {
  size_t total = 0;
  const size_t best = largest_region(r, &total).size();
  return total ? static_cast<double>(best) / static_cast<double>(total) : 0.0;
}

/// How often a blind agent that flies straight at its goal would collide: the share of `pairs`
/// random pairs of free cells of the largest region, 5 m to 0.75 x the horizontal diagonal apart,
/// whose straight segment (sampled every 2.5 cm) crosses a cell that is not free in the band the
/// drone's body sweeps at 1.4 m.
inline double blocked_line_share(const ScenePlan& plan, int pairs, uint64_t seed) {
  const NavigableRaster r = navigable_raster(plan.mesh, plan.bounds, 1.35f, 1.45f);
  size_t total = 0;
  const std::vector<size_t> cells = largest_region(r, &total);
  if (cells.empty()) return 0.0;
  const Eigen::Vector3f size = plan.bounds.size();
  const float far = 0.75f * std::hypot(size.x(), size.y());
  core::Rng rng(seed);
  auto draw = [&]() {
    const size_t c = cells[static_cast<size_t>(rng.integer(0, static_cast<int>(cells.size()) - 1))];
    return r.centre(static_cast<int>(c % r.nx), static_cast<int>(c / r.nx));
  };
  int drawn = 0, blocked = 0;
  for (int tries = 0; drawn < pairs && tries < 1000 * pairs; ++tries) {
    const Eigen::Vector2f a = draw();
    const Eigen::Vector2f b = draw();
    const float d = (b - a).norm();
    if (d < 5.f || d > far) continue;
    ++drawn;
    const int steps = static_cast<int>(std::ceil(d / 0.025f));
    for (int k = 0; k <= steps; ++k) {
      if (!r.free_at(a + (static_cast<float>(k) / static_cast<float>(steps)) * (b - a))) {
        ++blocked;
        break;
      }
    }
  }
  return drawn ? static_cast<double>(blocked) / drawn : 0.0;
}

inline void check_plan(const ScenePlan& plan, const FamilyLimits& lim) {
  SCOPED_TRACE("seed " + std::to_string(plan.seed));
  const CollisionMesh& m = plan.mesh;
  ASSERT_NO_THROW(m.validate("plan"));
  EXPECT_TRUE(is_closed(m));
  ASSERT_EQ(plan.triangle_material.size(), m.triangles.size());
  for (uint16_t k : plan.triangle_material) ASSERT_LT(k, plan.materials.size());

  // Every solid is wound outward.
  const SolidIndex solids(m);
  for (size_t s = 0; s < solids.triangles.size(); ++s) {
    double volume = 0.0;
    for (uint32_t t : solids.triangles[s]) {
      const auto& tri = m.triangles[t];
      volume += m.vertices[tri[0]].cast<double>().dot(
                    m.vertices[tri[1]].cast<double>().cross(m.vertices[tri[2]].cast<double>())) /
                6.0;
    }
    EXPECT_GT(volume, 0.0) << "solid " << s;
  }

  const Aabb& b = plan.bounds;
  EXPECT_EQ(b.min.z(), 0.f);
  const Eigen::Vector2f lo = b.size().head<2>().cwiseMin(b.size().head<2>().reverse());
  const Eigen::Vector2f hi = b.size().head<2>().cwiseMax(b.size().head<2>().reverse());
  EXPECT_GE(lo.x(), lim.min_size.x());
  EXPECT_LE(lo.x(), lim.max_size.x());
  EXPECT_GE(hi.y(), lim.min_size.y());
  EXPECT_LE(hi.y(), lim.max_size.y());
  EXPECT_GE(b.size().z(), lim.min_height);
  EXPECT_LE(b.size().z(), lim.max_height);
  EXPECT_GT(plan.flight_z_min, 0.f);
  EXPECT_LT(plan.flight_z_min, plan.flight_z_max);
  EXPECT_LE(plan.flight_z_max, b.max.z());

  const NavigableRaster r = navigable_raster(m, b, plan.flight_z_min, plan.flight_z_max);
  EXPECT_EQ(r.area_m2(), plan.navigable_area_m2);
  EXPECT_GE(plan.navigable_area_m2, lim.min_area);
  EXPECT_LE(plan.navigable_area_m2, lim.max_area);
  EXPECT_GE(connected_fraction(r), 0.97) << "the free space should be one connected region";
  // Passages stay wide enough for the planner, which inflates obstacles by 0.25 m.
  const NavigableRaster planner =
      navigable_raster(m, b, plan.flight_z_min, plan.flight_z_max, 0.25f);
  EXPECT_GE(connected_fraction(planner), 0.95) << "passages should stay flyable for the planner";
  EXPECT_GE(plan.gaussian_count, kMinGaussians);
  EXPECT_LE(plan.gaussian_count, kMaxGaussians);

  // The bounds centre is a safe spawn point, and free cells are outside every solid at all
  // altitudes of the band (the room interior is space, not inside a wall).
  const float mid = 0.5f * (plan.flight_z_min + plan.flight_z_max);
  const Eigen::Vector3f centre(b.center().x(), b.center().y(), mid);
  EXPECT_TRUE(r.free_at(centre.head<2>()));
  EXPECT_FALSE(solids.inside_any(centre));
  core::Rng rng(plan.seed);
  int probed = 0;
  for (int tries = 0; tries < 2000 && probed < 12; ++tries) {
    const int i = rng.integer(0, r.nx - 1), j = rng.integer(0, r.ny - 1);
    if (!r.free[static_cast<size_t>(j) * r.nx + i]) continue;
    ++probed;
    for (float z : {plan.flight_z_min, mid, plan.flight_z_max}) {
      const Eigen::Vector2f c = r.centre(i, j);
      EXPECT_FALSE(solids.inside_any({c.x(), c.y(), z}))
          << "free cell (" << c.x() << ", " << c.y() << ") at z " << z;
    }
  }
  EXPECT_EQ(probed, 12);
}

/// Blind straight flight fails in most of a family's scenes: over `seeds`, the mean blocked share
/// (blocked_line_share, 200 pairs each) is at least `min_mean` and no scene is below `min_each`.
/// The generators before the clutter in the band gave 0.2..0.45 means, with many scenes near 0.
inline void check_lines_blocked(Family family, const std::vector<uint64_t>& seeds, double min_mean,
                                double min_each) {
  double sum = 0.0;
  for (uint64_t seed : seeds) {
    const double share = blocked_line_share(plan_scene(family, seed), 200, seed);
    EXPECT_GE(share, min_each) << "seed " << seed;
    sum += share;
  }
  EXPECT_GE(sum / static_cast<double>(seeds.size()), min_mean);
}

/// Whether some triangle of the plan is made of a material with this texture kind.
inline bool has_kind(const ScenePlan& plan, TextureKind kind) {
  return std::any_of(plan.triangle_material.begin(), plan.triangle_material.end(),
                     [&](uint16_t m) { return plan.materials[m].kind == kind; });
}

}  // namespace skytopia::scene::procedural::testing
