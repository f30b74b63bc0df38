#include "engine/scene/procedural/texture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "engine/core/rng.h"

namespace skytopia::scene::procedural {
namespace {

using Eigen::Vector3f;

constexpr TextureKind kAll[] = {
    TextureKind::kPlain, TextureKind::kConcrete, TextureKind::kBrick,    TextureKind::kPlanks,
    TextureKind::kTiles, TextureKind::kAsphalt,  TextureKind::kPavement, TextureKind::kFacade,
    TextureKind::kBark,  TextureKind::kFoliage,  TextureKind::kGrass,    TextureKind::kSoil};

Material material(TextureKind kind, float contrast = 0.3f, uint32_t seed = 1) {
  const float scale = kind == TextureKind::kFacade ? 3.2f : 0.25f;
  return {kind, {0.6f, 0.45f, 0.35f}, {0.2f, 0.25f, 0.3f}, scale, contrast, seed};
}

// Standard deviation of the luminance over a 4 x 3 m wall (normal +y).
float wall_variation(const Material& m) {
  core::Rng rng(5);
  std::vector<float> lum;
  for (int i = 0; i < 4000; ++i) {
    const Vector3f p(rng.uniform(0.f, 4.f), 0.f, rng.uniform(0.f, 3.f));
    const Vector3f c = shade(m, p, {0, 1, 0});
    lum.push_back((c.x() + c.y() + c.z()) / 3.f);
  }
  double mean = 0, var = 0;
  for (float l : lum) mean += l;
  mean /= lum.size();
  for (float l : lum) var += (l - mean) * (l - mean);
  return static_cast<float>(std::sqrt(var / lum.size()));
}

TEST(Texture, EveryKindGivesFiniteColoursInRange) {
  core::Rng rng(1);
  for (TextureKind kind : kAll) {
    const Material m = material(kind);
    for (int i = 0; i < 500; ++i) {
      const Vector3f p(rng.uniform(-50.f, 50.f), rng.uniform(-50.f, 50.f), rng.uniform(-2.f, 20.f));
      Vector3f n(rng.normal(), rng.normal(), rng.normal());
      n.normalize();
      const Vector3f c = shade(m, p, n);
      EXPECT_TRUE(c.allFinite()) << texture_name(kind);
      EXPECT_TRUE((c.array() >= 0.f).all() && (c.array() <= 1.f).all()) << texture_name(kind);
      EXPECT_EQ(c, shade(m, p, n)) << "a pure function of its inputs";
    }
  }
}

TEST(Texture, NamesAreDistinct) {
  std::set<std::string> names;
  for (TextureKind kind : kAll) names.insert(std::string(texture_name(kind)));
  EXPECT_EQ(names.size(), std::size(kAll));
  EXPECT_EQ(texture_name(TextureKind::kBrick), "brick");
}

TEST(Texture, WeakSurfacesAreNearUniformAndPatternedOnesAreNot) {
  const Material weak = material(TextureKind::kPlain, 0.03f);
  EXPECT_TRUE(weakly_textured(weak));
  EXPECT_LT(wall_variation(weak), 0.01f);
  for (TextureKind kind :
       {TextureKind::kBrick, TextureKind::kPlanks, TextureKind::kTiles, TextureKind::kPavement,
        TextureKind::kFacade, TextureKind::kBark, TextureKind::kFoliage, TextureKind::kConcrete}) {
    const Material m = material(kind);
    EXPECT_FALSE(weakly_textured(m));
    EXPECT_GT(wall_variation(m), 0.03f) << texture_name(kind);
  }
}

TEST(Texture, BrickCoursesStayLevelOnTurnedWalls) {
  // Along a horizontal line on a wall of any yaw, the brick pattern repeats with the brick length;
  // going up, it changes course every 0.36 brick lengths.
  const Material m = material(TextureKind::kBrick, 0.f);
  for (float yaw : {0.f, 0.6f, 2.f}) {
    const Vector3f along(std::cos(yaw), std::sin(yaw), 0.f);
    const Vector3f n(-along.y(), along.x(), 0.f);
    int mortar = 0;
    for (int i = 0; i < 400; ++i) {
      const Vector3f p = 0.01f * static_cast<float>(i) * along + Vector3f(0, 0, 0.045f);
      if (shade(m, p, n).isApprox(m.accent, 0.2f)) ++mortar;
    }
    // 4 m of wall crosses ~16 head joints, each ~2 cm wide, so a handful of mortar samples.
    EXPECT_GT(mortar, 5) << "yaw " << yaw;
    EXPECT_LT(mortar, 80) << "yaw " << yaw;
  }
}

TEST(Texture, SeedsDecorrelateNoise) {
  int differ = 0;
  for (int i = 0; i < 100; ++i) {
    const Vector3f p(0.37f * i, 0.11f * i, 0.5f);
    if (shade(material(TextureKind::kConcrete, 0.3f, 1), p, {0, 0, 1}) !=
        shade(material(TextureKind::kConcrete, 0.3f, 2), p, {0, 0, 1}))
      ++differ;
  }
  EXPECT_GT(differ, 90);
}

TEST(Texture, ValueNoiseIsSmoothAndInRange) {
  core::Rng rng(4);
  for (int i = 0; i < 1000; ++i) {
    const Vector3f p(rng.uniform(-9.f, 9.f), rng.uniform(-9.f, 9.f), rng.uniform(-9.f, 9.f));
    const float v = value_noise(p, 3);
    EXPECT_GE(v, 0.f);
    EXPECT_LE(v, 1.f);
    EXPECT_NEAR(value_noise(p + Vector3f::Constant(1e-3f), 3), v, 0.01f);
  }
}

}  // namespace
}  // namespace skytopia::scene::procedural
