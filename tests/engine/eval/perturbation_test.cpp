// Visual perturbations change pixels the way each is meant to, and only then.
#include "engine/eval/perturbation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace skytopia::eval {
namespace {

render::Frame flat(uint8_t v) {
  render::Frame f = render::Frame::sized(32, 32, false, false);
  std::fill(f.rgb.begin(), f.rgb.end(), v);
  return f;
}

TEST(Perturbation, NamesRoundTrip) {
  for (Perturbation p : {Perturbation::kNone, Perturbation::kIllumination, Perturbation::kNoise,
                         Perturbation::kBlur})
    EXPECT_EQ(parse_perturbation(perturbation_name(p)), p);
  EXPECT_FALSE(parse_perturbation("fog"));
}

TEST(Perturbation, NoneLeavesTheFrame) {
  render::Frame f = flat(90), g = f;
  Perturber(Perturbation::kNone, 1).apply(&f, {1, 0, 0});
  EXPECT_EQ(f.rgb, g.rgb);
}

TEST(Perturbation, NoiseHasZeroMeanAndTheGivenSigma) {
  render::Frame f = flat(128);
  PerturbationStrength st;
  Perturber(Perturbation::kNoise, 5, st).apply(&f, {0, 0, 0});
  double sum = 0, sq = 0;
  for (uint8_t c : f.rgb)
    sum += c / 255.0 - 128 / 255.0, sq += std::pow(c / 255.0 - 128 / 255.0, 2);
  const double n = static_cast<double>(f.rgb.size());
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(sq / n), st.noise_sigma, 0.01);
}

TEST(Perturbation, IlluminationIsOneGainPerEpisode) {
  render::Frame a = flat(100), b = flat(100), c = flat(100);
  Perturber p(Perturbation::kIllumination, 11);
  p.apply(&a, {0, 0, 0});
  p.apply(&b, {0, 0, 0});
  EXPECT_EQ(a.rgb, b.rgb);  // the same change on every frame of the episode
  EXPECT_NE(a.rgb[0], 100);
  Perturber(Perturbation::kIllumination, 12).apply(&c, {0, 0, 0});
  EXPECT_NE(a.rgb[0], c.rgb[0]);  // another seed, another light
}

TEST(Perturbation, BlurSmearsAnEdgeAlongTheMotionAndKeepsFlatAreas) {
  render::Frame f = render::Frame::sized(32, 32, false, false);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x)
      for (int c = 0; c < 3; ++c) f.rgb[(y * 32 + x) * 3 + c] = x < 16 ? 0 : 255;
  render::Frame vertical_motion = f;
  Perturber(Perturbation::kBlur, 1).apply(&f, {0, 1.f, 0});  // sideways: horizontal smear
  EXPECT_GT(f.rgb[(10 * 32 + 15) * 3], 0);                   // the edge is smeared
  EXPECT_LT(f.rgb[(10 * 32 + 16) * 3], 255);
  EXPECT_EQ(f.rgb[(10 * 32 + 2) * 3], 0);  // far from it, unchanged
  EXPECT_EQ(f.rgb[(10 * 32 + 30) * 3], 255);
  Perturber(Perturbation::kBlur, 1).apply(&vertical_motion, {0, 0, 1.f});  // along the edge
  EXPECT_EQ(vertical_motion.rgb[(10 * 32 + 15) * 3], 0);
  EXPECT_EQ(vertical_motion.rgb[(10 * 32 + 16) * 3], 255);
}

}  // namespace
}  // namespace skytopia::eval
