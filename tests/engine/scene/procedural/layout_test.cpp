#include "engine/scene/procedural/layout.h"

#include <gtest/gtest.h>

namespace skytopia::scene::procedural {
namespace {

using Eigen::Vector2f;

TEST(Rect, NearAndContains) {
  const Rect a{{0, 0}, {1, 1}};
  EXPECT_TRUE(a.near({{1.5f, 0}, {2, 1}}, 0.6f));
  EXPECT_FALSE(a.near({{1.5f, 0}, {2, 1}}, 0.4f));
  EXPECT_TRUE(a.near({{0.5f, 0.5f}, {0.6f, 0.6f}}, 0.f));  // overlapping
  EXPECT_TRUE(a.contains({{0, 0}, {1, 0.5f}}));
  EXPECT_FALSE(a.contains({{0, 0}, {1.1f, 0.5f}}));
  EXPECT_EQ(Rect::around({1, 1}, {0.5f, 0.25f}).min, Vector2f(0.5f, 0.75f));
  EXPECT_EQ(a.shrunk(0.25f).max, Vector2f(0.75f, 0.75f));
}

TEST(Rect, YawedHalfBoundsTheTurnedRectangle) {
  EXPECT_NEAR((yawed_half({2, 1}, 0.f) - Vector2f(2, 1)).norm(), 0.f, 1e-6f);
  EXPECT_NEAR((yawed_half({2, 1}, 1.5707963f) - Vector2f(1, 2)).norm(), 0.f, 1e-5f);
  const Vector2f h = yawed_half({1, 1}, 0.7853982f);
  EXPECT_NEAR(h.x(), 1.41421f, 1e-4f);
}

TEST(FloorPlan, PlacedFootprintsKeepTheirGap) {
  core::Rng rng(11);
  FloorPlan plan({{0, 0}, {10, 10}});
  int placed = 0;
  for (int i = 0; i < 60; ++i) placed += plan.place({0.4f, 0.3f}, 0.7f, rng).has_value();
  EXPECT_GT(placed, 15);
  const auto& taken = plan.taken();
  ASSERT_EQ(taken.size(), static_cast<size_t>(placed));
  for (size_t i = 0; i < taken.size(); ++i) {
    EXPECT_TRUE(plan.area().contains(taken[i]));
    for (size_t j = i + 1; j < taken.size(); ++j) EXPECT_FALSE(taken[i].near(taken[j], 0.69f));
  }
  // Too big for the area: refused without touching the plan.
  EXPECT_FALSE(plan.place({6, 6}, 0.f, rng).has_value());
  EXPECT_EQ(plan.taken().size(), static_cast<size_t>(placed));
}

TEST(FloorPlan, PlacementFollowsTheSeed) {
  auto run = [](uint64_t seed) {
    core::Rng rng(seed);
    FloorPlan plan({{0, 0}, {8, 8}});
    std::vector<Vector2f> out;
    for (int i = 0; i < 10; ++i) {
      if (auto c = plan.place({0.5f, 0.5f}, 0.5f, rng)) out.push_back(*c);
    }
    return out;
  };
  EXPECT_EQ(run(3), run(3));
  EXPECT_NE(run(3), run(4));
}

TEST(Layout, HelpersDrawInAFixedOrder) {
  core::Rng a(5), b(5);
  const Vector2f v = uniform2(a, {0, 10}, {1, 11});
  const float x = b.uniform(0.f, 1.f);
  const float y = b.uniform(10.f, 11.f);
  EXPECT_EQ(v, Vector2f(x, y));
  SceneLayout layout;
  core::Rng rng(1);
  EXPECT_EQ(layout.add_material(make_material(TextureKind::kBrick, {0.5f, 0.3f, 0.2f},
                                              {0.7f, 0.7f, 0.7f}, 0.25f, 0.3f, rng)),
            0);
  const Material& m = layout.materials[0];
  EXPECT_EQ(m.kind, TextureKind::kBrick);
  EXPECT_NEAR(m.base.x(), 0.5f, 0.5f * 0.06f + 1e-6f);
  const Eigen::Vector3f j = jitter({2.f, 0.5f, -1.f}, 0.1f, rng);
  EXPECT_EQ(j.x(), 1.f);
  EXPECT_EQ(j.z(), 0.f);
}

}  // namespace
}  // namespace skytopia::scene::procedural
