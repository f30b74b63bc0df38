// The scene cache: one load per scene, the grid and renderer made once and on first use, the
// scene used longest ago dropped at capacity while its holders keep it, and a clear error for an
// unknown scene.
#include "engine/nav/scene_cache.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <thread>
#include <vector>

#include "engine/core/error.h"
#include "engine/render/camera.h"
#include "engine/scene/scene_generator.h"

namespace skytopia::nav {
namespace {

namespace fs = std::filesystem;

class SceneCacheTest : public ::testing::Test {
 protected:
  // One generated scene saved under three folders: three scenes to the cache.
  static void SetUpTestSuite() {
    const scene::Scene s = scene::generate_scene(*scene::find_scene("indoor-01"));
    root_ = new std::string(::testing::TempDir() + "/scene_cache_test");
    fs::remove_all(*root_);
    for (const char* name : {"a", "b", "c"}) scene::save_scene(s, *root_ + "/" + name);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  static std::string dir(const char* name) { return *root_ + "/" + name; }
  static std::string* root_;
};
std::string* SceneCacheTest::root_ = nullptr;

TEST_F(SceneCacheTest, LoadsEachSceneOnceAndDropsTheOneUsedLongestAgo) {
  SceneCache cache({.backend = render::Backend::kCpu, .threads = 1, .capacity = 2});
  const std::shared_ptr<CachedScene> a = cache.get(dir("a"));
  EXPECT_EQ(cache.get(dir("a")), a);
  EXPECT_GT(a->scene.gaussians.size(), 0u);
  cache.get(dir("b"));
  cache.get(dir("a"));  // a is now the last used, so c drops b
  cache.get(dir("c"));
  EXPECT_TRUE(cache.has(dir("a")));
  EXPECT_FALSE(cache.has(dir("b")));
  EXPECT_TRUE(cache.has(dir("c")));
  cache.get(dir("b"));  // drops a, which its holder keeps
  EXPECT_FALSE(cache.has(dir("a")));
  EXPECT_GT(a->scene.gaussians.size(), 0u);
  EXPECT_NE(cache.get(dir("a")), a);  // loaded anew
}

TEST_F(SceneCacheTest, MakesTheGridAndTheRendererOnceAsTheirOwnCallsWould) {
  SceneCache cache({.backend = render::Backend::kCpu, .threads = 1, .capacity = 1});
  const std::shared_ptr<CachedScene> s = cache.get(dir("a"));
  const scene::SceneSpec& spec = s->scene.spec;
  const OccupancyGrid own = OccupancyGrid::from_sdf(s->scene.sdf, spec.bounds, spec.flight_z_min,
                                                    spec.flight_z_max, kDefaultInflation);
  EXPECT_EQ(&s->grid(), &s->grid());
  EXPECT_EQ(s->grid().nx(), own.nx());
  EXPECT_EQ(s->grid().ny(), own.ny());
  for (int y = 0; y < own.ny(); ++y)
    for (int x = 0; x < own.nx(); ++x) EXPECT_EQ(s->grid().free(x, y), own.free(x, y));

  EXPECT_EQ(&s->renderer(), &s->renderer());
  const std::unique_ptr<render::Renderer> fresh = render::make_renderer(render::Backend::kCpu, 1);
  fresh->set_cloud(s->scene.gaussians, spec.transform);
  const render::Camera cam =
      render::Camera::from_body(render::Intrinsics::from_fov(90.f, 32, 32), spec.bounds.center(),
                                render::orientation_from_ypr(0, 0, 0), {});
  EXPECT_EQ(s->renderer().render(cam).rgb, fresh->render(cam).rgb);
}

TEST_F(SceneCacheTest, ThreadsAskingForOneSceneGetOneScene) {
  SceneCache cache({.backend = render::Backend::kCpu, .threads = 1, .capacity = 2});
  std::vector<std::shared_ptr<CachedScene>> got(4);
  std::vector<std::thread> threads;
  for (size_t i = 0; i < got.size(); ++i)
    threads.emplace_back([&, i] { got[i] = cache.get(dir("b")); });
  for (std::thread& t : threads) t.join();
  for (const std::shared_ptr<CachedScene>& s : got) EXPECT_EQ(s, cache.get(dir("b")));
}

TEST(SceneCache, AnUnknownSceneIsAnErrorNamingIt) {
  SceneCache cache;
  try {
    cache.get("no-such-scene");
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-scene"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(cache.has("no-such-scene"));
}

}  // namespace
}  // namespace skytopia::nav
