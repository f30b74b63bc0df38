#include "engine/scene/scene_spec.h"

#include <gtest/gtest.h>

#include "engine/core/error.h"

namespace skytopia::scene {
namespace {

SceneSpec example() {
  SceneSpec s;
  s.id = "urban-07";
  s.family = "urban";
  s.seed = 0xFEEDFACECAFEull;
  s.split = "train";
  s.source = "procedural/1";
  s.bounds = {{-10, -30, 0}, {10, 30, 8}};
  s.flight_z_min = 0.8f;
  s.flight_z_max = 2.5f;
  s.navigable_area_m2 = 1043.25;
  s.transform.rotation = Eigen::Quaternionf(Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitX()));
  s.transform.translation = {1, 2, 3};
  s.transform.scale = 2.f;
  s.gaussian_count = 312000;
  s.sh_degree = 0;
  s.triangle_count = 45000;
  return s;
}

TEST(SceneSpec, RoundTrip) {
  const SceneSpec s = example();
  const SceneSpec back = parse_scene_spec(format_scene_spec(s), "scene.json");
  EXPECT_EQ(back.id, s.id);
  EXPECT_EQ(back.seed, s.seed);
  EXPECT_EQ(back.bounds.max, s.bounds.max);
  EXPECT_FLOAT_EQ(back.flight_z_max, 2.5f);
  EXPECT_DOUBLE_EQ(back.navigable_area_m2, s.navigable_area_m2);
  EXPECT_TRUE(back.transform.rotation.isApprox(s.transform.rotation));
  EXPECT_EQ(back.gaussian_count, 312000u);
  EXPECT_EQ(back.triangle_count, 45000u);
  EXPECT_TRUE((back.transform.apply({1, 0, 0}) - s.transform.apply({1, 0, 0})).norm() < 1e-5f);
}

void expect_error(const std::string& text, const std::string& fragment) {
  try {
    parse_scene_spec(text, "bad/scene.json");
    FAIL() << "accepted: " << text;
  } catch (const core::InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("bad/scene.json: ", 0), 0u) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(SceneSpec, BadFilesNameTheProblem) {
  const std::string good = format_scene_spec(example());
  expect_error("", "not valid JSON");
  expect_error("[1, 2]", "object");
  expect_error("{\"format\": \"skytopia-scene\", \"version\": 1}", "missing key 'id'");
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  expect_error(replaced("\"version\": 1", "\"version\": 99"), "newer");
  expect_error(replaced("\"seed\": ", "\"seed\": -"), "'seed'");
  expect_error(replaced("\"scale\": 2.0", "\"scale\": 0.0"), "transform.scale");
  expect_error(replaced("\"sh_degree\": 0", "\"sh_degree\": 7"), "sh_degree");
  expect_error(replaced("\"source\": \"mesh\"", "\"source\": \"magic\""), "sdf.source");
  // Unknown keys are fine: newer writers may add some.
  EXPECT_NO_THROW(parse_scene_spec(replaced("\"id\":", "\"comment\": \"hi\", \"id\":"), "x"));
}

}  // namespace
}  // namespace skytopia::scene
