#include "engine/scene/distance_transform.h"

#include <gtest/gtest.h>

#include "engine/core/rng.h"

namespace skytopia::scene {
namespace {

TEST(DistanceTransform, OneDimensionalMatchesBruteForce) {
  core::Rng rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = rng.integer(1, 40);
    std::vector<float> f(n);
    for (auto& v : f) v = rng.chance(0.2) ? rng.uniform(0.f, 5.f) : kEdtFar;
    std::vector<float> expect(n);
    for (int q = 0; q < n; ++q) {
      float best = kEdtFar * 2;
      for (int p = 0; p < n; ++p)
        best = std::min(best, static_cast<float>((q - p) * (q - p)) + f[p]);
      expect[q] = best;
    }
    EdtScratch scratch;
    distance_transform_1d(f.data(), n, 1, &scratch);
    for (int q = 0; q < n; ++q) {
      if (expect[q] < 1e10f) {
        EXPECT_NEAR(f[q], expect[q], 1e-3f) << "n=" << n << " q=" << q;
      }
    }
  }
}

// Grids narrower and wider than the 16-line blocks the y and z passes copy through.
class DistanceTransform3d : public ::testing::TestWithParam<Eigen::Vector3i> {};

TEST_P(DistanceTransform3d, MatchesBruteForce) {
  const Eigen::Vector3i dims = GetParam();
  core::Rng rng(11);
  std::vector<Eigen::Vector3i> seeds;
  std::vector<float> f(dims.prod(), kEdtFar);
  for (int s = 0; s < 6; ++s) {
    Eigen::Vector3i c(rng.integer(0, dims.x() - 1), rng.integer(0, dims.y() - 1),
                      rng.integer(0, dims.z() - 1));
    seeds.push_back(c);
    f[c.x() + dims.x() * (c.y() + dims.y() * c.z())] = 0.f;
  }
  squared_distance_transform(&f, dims, 2);
  for (int k = 0; k < dims.z(); ++k)
    for (int j = 0; j < dims.y(); ++j)
      for (int i = 0; i < dims.x(); ++i) {
        int best = 1 << 30;
        for (const auto& s : seeds)
          best = std::min(best, (Eigen::Vector3i(i, j, k) - s).squaredNorm());
        ASSERT_FLOAT_EQ(f[i + dims.x() * (j + dims.y() * k)], static_cast<float>(best))
            << i << "," << j << "," << k;
      }
}

INSTANTIATE_TEST_SUITE_P(Sizes, DistanceTransform3d,
                         ::testing::Values(Eigen::Vector3i(13, 7, 9), Eigen::Vector3i(37, 5, 6),
                                           Eigen::Vector3i(1, 20, 3), Eigen::Vector3i(48, 33, 2)));

}  // namespace
}  // namespace skytopia::scene
