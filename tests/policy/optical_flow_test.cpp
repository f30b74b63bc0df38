// The classical flow that f_φ's pretraining regresses: known synthetic motions come back.
#include "policy/optical_flow.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "engine/core/error.h"

namespace skytopia::policy {
namespace {

constexpr int kSize = 64;

// A smooth texture (a few sinusoids, periods of 10-40 px) sampled at the pixel grid after the
// camera's image moved by `warp`: pixel (px, py) shows the texture at warp(px, py).
torch::Tensor render(const std::function<std::pair<double, double>(double, double)>& warp) {
  torch::Tensor img = torch::empty({1, 3, kSize, kSize});
  auto a = img.accessor<float, 4>();
  for (int py = 0; py < kSize; ++py)
    for (int px = 0; px < kSize; ++px) {
      const auto [x, y] = warp(px, py);
      const double v = 0.5 + 0.15 * std::sin(0.31 * x + 0.7) + 0.12 * std::cos(0.23 * y - 0.4) +
                       0.1 * std::sin(0.17 * x + 0.41 * y) + 0.08 * std::cos(0.52 * x - 0.2 * y);
      for (int c = 0; c < 3; ++c) a[0][c][py][px] = static_cast<float>(v);
    }
  return img;
}

TEST(GlobalFlow, RecoversASubpixelShiftInEveryTerm) {
  const torch::Tensor from = render([](double x, double y) { return std::pair{x, y}; });
  // The content moves 0.8 px right and 0.5 px up: pixel p now shows what was at p − shift.
  const torch::Tensor to = render([](double x, double y) { return std::pair{x - 0.8, y + 0.5}; });
  const torch::Tensor f = global_flow(from, to).squeeze(0);
  ASSERT_EQ(f.size(0), kFlowFeatures);
  EXPECT_NEAR(f[0].item<float>(), 0.8f, 0.08f);
  EXPECT_NEAR(f[3].item<float>(), -0.5f, 0.08f);
  for (int i : {1, 2, 4, 5}) EXPECT_NEAR(f[i].item<float>(), 0.f, 0.08f) << i;
  for (int q = 0; q < 4; ++q) {
    EXPECT_NEAR(f[6 + 2 * q].item<float>(), 0.8f, 0.12f) << q;
    EXPECT_NEAR(f[7 + 2 * q].item<float>(), -0.5f, 0.12f) << q;
  }
}

TEST(CellFlow, FindsTheShiftInEveryCellAndTheSpreadOfAZoom) {
  const torch::Tensor from = render([](double x, double y) { return std::pair{x, y}; });
  const torch::Tensor shifted = render([](double x, double y) {
    return std::pair{x + 0.6, y - 0.4};
  });
  const torch::Tensor c = cell_flow(from, shifted, 8).squeeze(0);  // [64, 2]
  ASSERT_EQ(c.sizes(), (std::vector<int64_t>{64, 2}));
  for (int row = 1; row < 7; ++row)  // the inner cells: the border ones see replicated edges
    for (int col = 1; col < 7; ++col) {
      EXPECT_NEAR(c[row * 8 + col][0].item<float>(), -0.6f, 0.15f) << row << "," << col;
      EXPECT_NEAR(c[row * 8 + col][1].item<float>(), 0.4f, 0.15f) << row << "," << col;
    }
  // A zoom moves the left column left and the right one right, row-major order.
  const double centre = (kSize - 1) / 2.0;
  const torch::Tensor zoomed = render([&](double x, double y) {
    return std::pair{centre + (x - centre) / 1.03, centre + (y - centre) / 1.03};
  });
  const torch::Tensor z = cell_flow(from, zoomed, 8).squeeze(0);
  EXPECT_LT(z[3 * 8 + 1][0].item<float>(), -0.3f);
  EXPECT_GT(z[3 * 8 + 6][0].item<float>(), 0.3f);
  EXPECT_LT(z[1 * 8 + 3][1].item<float>(), -0.3f);
  EXPECT_GT(z[6 * 8 + 3][1].item<float>(), 0.3f);
  EXPECT_THROW(cell_flow(from, shifted, 5), core::InputError);
}

TEST(GlobalFlow, ReadsAZoomAsDivergence) {
  // Flying forward: the content spreads out from the centre by 2 %.
  const double c = (kSize - 1) / 2.0, zoom = 1.02;
  const torch::Tensor from = render([](double x, double y) { return std::pair{x, y}; });
  const torch::Tensor to = render([&](double x, double y) {
    return std::pair{c + (x - c) / zoom, c + (y - c) / zoom};
  });
  const torch::Tensor f = global_flow(from, to).squeeze(0);
  // u = (zoom − 1)·(x_px − c) ≈ 0.02 · 31.5 · x in the [−1, 1] coordinates.
  const float slope = static_cast<float>((zoom - 1) / zoom * c);
  EXPECT_NEAR(f[0].item<float>(), 0.f, 0.06f);
  EXPECT_NEAR(f[3].item<float>(), 0.f, 0.06f);
  EXPECT_NEAR(f[1].item<float>(), slope, 0.15f * slope);
  EXPECT_NEAR(f[5].item<float>(), slope, 0.15f * slope);
  // The quadrants move apart: left ones left, top ones up.
  EXPECT_LT(f[6].item<float>(), -0.2f);
  EXPECT_GT(f[8].item<float>(), 0.2f);
  EXPECT_LT(f[7].item<float>(), -0.2f);
  EXPECT_GT(f[13].item<float>(), 0.2f);
}

TEST(GlobalFlow, IsZeroForAStillOrBlankFrame) {
  const torch::Tensor from = render([](double x, double y) { return std::pair{x, y}; });
  EXPECT_LT(global_flow(from, from).abs().max().item<float>(), 1e-5f);
  const torch::Tensor blank = torch::full({2, 3, kSize, kSize}, 0.5f);
  const torch::Tensor f = global_flow(blank, blank);
  EXPECT_EQ(f.sizes(), (std::vector<int64_t>{2, kFlowFeatures}));
  EXPECT_TRUE(torch::isfinite(f).all().item<bool>());
  EXPECT_LT(f.abs().max().item<float>(), 1e-5f);
}

}  // namespace
}  // namespace skytopia::policy
