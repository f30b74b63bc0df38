// Plans every catalogue scene (the figures the paper's platform is described by), checks that
// flying straight at the goal is blocked in most of them, and samples full-size scenes twice.
// Slow under sanitizers.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "engine/scene/catalogue.h"
#include "engine/scene/procedural/procedural.h"
#include "tests/engine/scene/procedural/plan_checks.h"

namespace skytopia::scene::procedural {
namespace {

TEST(CataloguePlans, MeanNavigableAreaMatchesThePlatform) {
  double sum = 0.0, family_sum[3] = {0, 0, 0};
  int family_n[3] = {0, 0, 0};
  size_t gaussians = 0;
  for (const CatalogueEntry& e : catalogue()) {
    const ScenePlan plan = plan_scene(e.family, e.seed);
    EXPECT_GT(plan.navigable_area_m2, 20.0) << e.id;
    EXPECT_GE(plan.gaussian_count, kMinGaussians) << e.id;
    EXPECT_LE(plan.gaussian_count, kMaxGaussians) << e.id;
    sum += plan.navigable_area_m2;
    family_sum[static_cast<int>(e.family)] += plan.navigable_area_m2;
    ++family_n[static_cast<int>(e.family)];
    gaussians += plan.gaussian_count;
  }
  const double mean = sum / static_cast<double>(catalogue().size());
  std::printf(
      "mean navigable area %.1f m^2 (paper: 805); indoor %.1f, urban %.1f, vegetation %.1f;"
      " mean Gaussians %zu\n",
      mean, family_sum[0] / family_n[0], family_sum[1] / family_n[1], family_sum[2] / family_n[2],
      gaussians / catalogue().size());
  EXPECT_GE(mean, 600.0);
  EXPECT_LE(mean, 1000.0);
}

// A blind agent flying straight at its goal should collide on most episodes of every family: the
// mean blocked share of a family is at least 0.72, and at most a tenth of its scenes fall below
// 0.5.
TEST(CataloguePlans, StraightFlightIsMostlyBlockedInEveryFamily) {
  double sum[3] = {0, 0, 0};
  int n[3] = {0, 0, 0}, low[3] = {0, 0, 0};
  for (const CatalogueEntry& e : catalogue()) {
    const double share = testing::blocked_line_share(plan_scene(e.family, e.seed), 300, e.seed);
    const int f = static_cast<int>(e.family);
    sum[f] += share;
    low[f] += share < 0.5;
    ++n[f];
  }
  for (int f = 0; f < 3; ++f) {
    const std::string name(family_name(static_cast<Family>(f)));
    std::printf("%s: mean blocked share %.3f, %d of %d scenes below 0.5\n", name.c_str(),
                sum[f] / n[f], low[f], n[f]);
    EXPECT_GE(sum[f] / n[f], 0.72) << name;
    EXPECT_LE(low[f] * 10, n[f]) << name;
  }
}

template <typename T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

TEST(CataloguePlans, FullScenesAreByteIdenticalAcrossRuns) {
  for (const char* id : {"indoor-07", "urban-13", "vegetation-09"}) {
    const CatalogueEntry* e = find_scene(id);
    const GaussianCloud a = sample_gaussians(plan_scene(e->family, e->seed));
    const GaussianCloud b = sample_gaussians(plan_scene(e->family, e->seed));
    ASSERT_EQ(a.size(), plan_scene(e->family, e->seed).gaussian_count) << id;
    EXPECT_TRUE(same_bytes(a.positions, b.positions) && same_bytes(a.scales, b.scales) &&
                same_bytes(a.rotations, b.rotations) && same_bytes(a.opacities, b.opacities) &&
                same_bytes(a.sh, b.sh))
        << id;
  }
}

}  // namespace
}  // namespace skytopia::scene::procedural
