// `skytopia scene ...` as a user runs it: real captures import, every kind of bad input exits 2
// with one line that names the input, and a failed import never damages a scene that was already
// saved.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/render/image_io.h"
#include "engine/scene/catalogue.h"
#include "tests/server/cli/cli_test_util.h"

namespace {

namespace fs = std::filesystem;
using skytopia::testing::Result;
using skytopia::testing::slurp;

class SceneCli : public skytopia::testing::CliTest {};

const std::string kInria = std::string(SKYTOPIA_TESTDATA_DIR) + "/inria-sh3-3027.ply";
const std::string kSplat = std::string(SKYTOPIA_TESTDATA_DIR) + "/antimatter-5691.splat";

TEST_F(SceneCli, VersionAndHelpOnEveryVerb) {
  EXPECT_EQ(run("--version").code, 0);
  for (const std::string verb : {"", "scene ", "scene list ", "scene generate ", "scene info ",
                                 "scene import ", "scene render ", "scene map "}) {
    const Result r = run(verb + "--help");
    EXPECT_EQ(r.code, 0) << verb;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << verb << r.out;
  }
  EXPECT_EQ(run("no-such-verb").code, 2);
  EXPECT_EQ(run("scene import").code, 2);  // missing required arguments
}

TEST_F(SceneCli, ListsTheCatalogue) {
  const Result r = run("scene list");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("94 scenes: 18 indoor, 48 urban, 28 vegetation; 89 train, 5 ood"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("urban-07"), std::string::npos);
}

// A cached scene of an older catalogue version is regenerated; one of a newer version (another
// build's cache) is refused with one line naming it, and left as it was.
TEST_F(SceneCli, TheCacheFollowsTheCatalogueVersion) {
  ASSERT_EQ(run("scene generate indoor-01").code, 0);
  const fs::path spec = dir_ / "cache" / "indoor-01" / "scene.json";
  const auto with_version = [&](int v) {
    nlohmann::json j = nlohmann::json::parse(slurp(spec));
    j["catalogue_version"] = v;
    std::ofstream(spec) << j.dump(2);
  };
  EXPECT_EQ(nlohmann::json::parse(slurp(spec))["catalogue_version"],
            skytopia::scene::kCatalogueVersion);
  const std::string map = " --resolution 0.2 --out '" + (dir_ / "map.png").string() + "'";
  with_version(skytopia::scene::kCatalogueVersion - 1);
  Result r = run("scene map indoor-01" + map);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("generating indoor-01"), std::string::npos) << r.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(spec))["catalogue_version"],
            skytopia::scene::kCatalogueVersion);

  with_version(skytopia::scene::kCatalogueVersion + 1);
  const std::string before = slurp(spec);
  r = run("scene map indoor-01" + map);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("newer than this build's"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(slurp(spec), before);
  const nlohmann::json list = nlohmann::json::parse(run("scene list --json").out);
  EXPECT_EQ(list[0]["catalogue_version"], skytopia::scene::kCatalogueVersion);
}

TEST_F(SceneCli, ImportsRealCaptures) {
  Result r = run("scene import '" + kInria + "' --out '" + (dir_ / "inria").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("gaussians  3027  (SH degree 3)"), std::string::npos) << r.out;
  r = run("scene info '" + (dir_ / "inria").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("gaussians  3027  (SH degree 3)"), std::string::npos) << r.out;

  r = run("scene import '" + kSplat + "' --out '" + (dir_ / "splat").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("gaussians  5691  (SH degree 0)"), std::string::npos) << r.out;
  r = run("scene info '" + kSplat + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("gaussians  5691  (SH degree 0)"), std::string::npos) << r.out;
}

TEST_F(SceneCli, ImportsAPropertySubsetWithAMesh) {
  // No normals, no f_rest, an unknown extra property, properties out of the usual order.
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float opacity\nproperty float x\n"
      "property float y\nproperty float z\nproperty float f_dc_0\nproperty float f_dc_1\n"
      "property float f_dc_2\nproperty float scale_0\nproperty float scale_1\nproperty float "
      "scale_2\n"
      "property float rot_0\nproperty float rot_1\nproperty float rot_2\nproperty float rot_3\n"
      "property uchar confidence\nend_header\n"
      "2 0 0 0 0.1 0.2 0.3 -3 -3 -5 1 0 0 0 7\n"
      "2 1 0 0 0.1 0.2 0.3 -3 -3 -5 1 0 0 0 7\n"
      "2 0 1 2 0.1 0.2 0.3 -3 -3 -5 1 0 0 0 7\n";
  const fs::path capture = write("subset.ply", ply);
  const fs::path mesh = write("floor.obj", "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\nf 1 2 3 4\n");
  const Result r = run("scene import '" + capture.string() + "' --up z --mesh '" + mesh.string() +
                       "' --out '" + (dir_ / "subset").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("gaussians  3  (SH degree 0)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mesh       2 triangles"), std::string::npos) << r.out;
}

TEST_F(SceneCli, BadCapturesExitTwoWithOneLine) {
  const std::string good = slurp(kInria);
  const size_t header_end = good.find("end_header\n") + 11;
  const std::string header = good.substr(0, header_end);

  const fs::path truncated = write("truncated.ply", good.substr(0, good.size() / 2));
  std::string more = header;
  more.replace(more.find("element vertex 3027"), 19, "element vertex 3028");
  const fs::path too_many = write("too_many.ply", more + good.substr(header_end));
  std::string huge = header;
  huge.replace(huge.find("element vertex 3027"), 19, "element vertex 1099511627776");
  const fs::path enormous = write("enormous.ply", huge + good.substr(header_end));
  std::string nan = good;
  const float qnan = std::numeric_limits<float>::quiet_NaN(),
              inf = std::numeric_limits<float>::infinity();
  std::memcpy(nan.data() + header_end + 4, &qnan, 4);  // vertex 0, y
  const fs::path has_nan = write("nan.ply", nan);
  std::string infs = good;
  std::memcpy(infs.data() + header_end + 62 * 4 * 10, &inf, 4);  // vertex 10, x
  const fs::path has_inf = write("inf.ply", infs);
  const fs::path empty = write("empty.ply", "");
  const fs::path unknown = write("capture.xyz", "1 2 3\n");
  const fs::path bad_splat = write("bad.splat", slurp(kSplat).substr(0, 32 * 10 + 7));
  const fs::path empty_splat = write("empty.splat", "");
  const fs::path no_end = write(
      "no_end.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n");

  for (const fs::path& p : {truncated, too_many, enormous, has_nan, has_inf, empty, unknown,
                            bad_splat, empty_splat, no_end}) {
    expect_bad_input("scene info '" + p.string() + "'", p.string());
    expect_bad_input("scene import '" + p.string() + "' --out '" + (dir_ / "out").string() + "'",
                     p.string());
  }
  expect_bad_input("scene info '" + (dir_ / "missing.ply").string() + "'", "missing.ply");
  expect_bad_input("scene import '" + (dir_ / "missing.ply").string() + "' --out '" +
                       (dir_ / "o").string() + "'",
                   "missing.ply");
  // An output folder that cannot be created (its parent is a file).
  const fs::path blocker = write("blocker.txt", "x");
  expect_bad_input("scene import '" + kSplat + "' --out '" + (blocker / "scene").string() + "'",
                   blocker.string());
  expect_bad_input("scene info no-such-scene-01", "no-such-scene-01");
  expect_bad_input("scene generate no-such-scene-01", "no-such-scene-01");
  expect_bad_input("scene import '" + kInria + "' --up w --out '" + (dir_ / "o").string() + "'",
                   "--up");
  expect_bad_input("scene import '" + kInria + "' --scale -2 --out '" + (dir_ / "o").string() + "'",
                   "--scale");
}

TEST_F(SceneCli, BadMeshesExitTwoAndKeepTheSavedScene) {
  const fs::path scene = dir_ / "kept";
  const fs::path good_mesh =
      write("good.obj", "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\nf 1 2 3\nf 1 3 4\n");
  ASSERT_EQ(run("scene import '" + kInria + "' --mesh '" + good_mesh.string() + "' --out '" +
                scene.string() + "'")
                .code,
            0);
  const std::string spec_before = slurp(scene / "scene.json");

  const std::vector<fs::path> bad = {
      write("out_of_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"),
      write("negative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -7\n"),
      write("degenerate.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 1 2\n"),
      write("no_faces.obj", "v 0 0 0\nv 1 0 0\n"),
      write("bad_index.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
            "float z\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 "
            "0\n3 0 1 5\n"),
      write("nan.obj", "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
      write("mesh.stl", "solid x\n"),
  };
  for (const fs::path& m : bad) {
    expect_bad_input(
        "scene import '" + kInria + "' --mesh '" + m.string() + "' --out '" + scene.string() + "'",
        m.string());
    expect_bad_input("scene info '" + m.string() + "'", m.string());
  }
  EXPECT_EQ(slurp(scene / "scene.json"), spec_before);
  EXPECT_EQ(run("scene info '" + scene.string() + "'").code, 0);
}

TEST_F(SceneCli, DamagedSceneFolderIsBadInput) {
  const fs::path scene = dir_ / "damaged";
  ASSERT_EQ(run("scene import '" + kSplat + "' --out '" + scene.string() + "'").code, 0);
  std::ofstream(scene / "scene.json", std::ios::trunc)
      << "{\"format\": \"skytopia-scene\", \"version\": 1}";
  expect_bad_input("scene info '" + scene.string() + "'", "scene.json");
  std::ofstream(scene / "scene.json", std::ios::trunc) << "{not json";
  expect_bad_input("scene info '" + scene.string() + "'", "scene.json");
}

// Width, height, bit depth and colour type from a PNG's IHDR chunk; zeros when it is not a PNG.
struct PngHeader {
  uint32_t width = 0, height = 0;
  int bit_depth = 0, color_type = 0;
};

PngHeader png_header(const fs::path& p) {
  const std::string b = slurp(p);
  PngHeader h;
  if (b.size() < 26 || b.compare(1, 3, "PNG") != 0) return h;
  auto be32 = [&](size_t at) {
    return (uint32_t{static_cast<uint8_t>(b[at])} << 24) |
           (uint32_t{static_cast<uint8_t>(b[at + 1])} << 16) |
           (uint32_t{static_cast<uint8_t>(b[at + 2])} << 8) |
           uint32_t{static_cast<uint8_t>(b[at + 3])};
  };
  h.width = be32(16);
  h.height = be32(20);
  h.bit_depth = static_cast<uint8_t>(b[24]);
  h.color_type = static_cast<uint8_t>(b[25]);
  return h;
}

TEST_F(SceneCli, RendersViewsDepthTurntablesAndMaps) {
  const std::string scene = (dir_ / "inria").string();
  ASSERT_EQ(run("scene import '" + kInria + "' --out '" + scene + "'").code, 0);

  const fs::path view = dir_ / "view.png", depth = dir_ / "depth.png";
  Result r = run("scene render '" + scene +
                 "' --pose 0,-3,1.4,90,5,0 --size 64x48 --renderer cpu --out '" + view.string() +
                 "' --depth '" + depth.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("cpu renderer"), std::string::npos) << r.out;
  PngHeader h = png_header(view);
  EXPECT_EQ(h.width, 64u);
  EXPECT_EQ(h.height, 48u);
  EXPECT_EQ(h.bit_depth, 8);
  EXPECT_EQ(h.color_type, 2);  // RGB
  h = png_header(depth);
  EXPECT_EQ(h.width, 64u);
  EXPECT_EQ(h.bit_depth, 16);
  EXPECT_EQ(h.color_type, 0);  // grey

  r = run("scene render '" + scene + "' --orbit 3 --size 32 --out '" + (dir_ / "orbit").string() +
          "'");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* name : {"view_000.png", "view_001.png", "view_002.png"}) {
    EXPECT_EQ(png_header(dir_ / "orbit" / name).width, 32u) << name;
    // From outside the capture, looking at it: the object fills part of every view.
    const skytopia::render::Frame f = skytopia::render::read_png((dir_ / "orbit" / name).string());
    size_t lit = 0;
    for (size_t i = 0; i < f.pixels(); ++i)
      lit += f.rgb[3 * i] + f.rgb[3 * i + 1] + f.rgb[3 * i + 2] > 30 ? 1 : 0;
    EXPECT_GT(lit, f.pixels() / 20) << name;
    EXPECT_LT(lit, f.pixels()) << name << ": the whole view is inside the object";
  }

  const fs::path map = dir_ / "map.png";
  r = run("scene map '" + scene + "' --resolution 0.2 --out '" + map.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  h = png_header(map);
  EXPECT_GT(h.width, 10u);
  EXPECT_GT(h.height, 10u);
}

TEST_F(SceneCli, BadRenderArgumentsExitTwoWithOneLine) {
  const std::string scene = (dir_ / "splat").string();
  ASSERT_EQ(run("scene import '" + kSplat + "' --out '" + scene + "'").code, 0);
  const std::string out = " --out '" + (dir_ / "v.png").string() + "'";
  expect_bad_input("scene render '" + scene + "' --pose 1,2" + out, "--pose");
  expect_bad_input("scene render '" + scene + "' --pose 1,2,x,4" + out, "--pose");
  expect_bad_input("scene render '" + scene + "' --pose 0,0,1,0 --size 3" + out, "--size");
  expect_bad_input("scene render '" + scene + "' --pose 0,0,1,0 --size 64xq" + out, "--size");
  expect_bad_input("scene render '" + scene + "' --pose 0,0,1,0 --renderer vulkan" + out,
                   "--renderer");
  expect_bad_input("scene render '" + scene + "' --pose 0,0,1,0 --orbit 3" + out, "scene render");
  expect_bad_input("scene render no-such-scene --pose 0,0,1,0" + out, "no-such-scene");
  expect_bad_input("scene render '" + scene + "' --orbit 2 --radius -3 --out '" +
                       (dir_ / "orbit").string() + "'",
                   "--radius");
  const std::string unwritable = (dir_ / "missing" / "v.png").string();
  expect_bad_input(
      "scene render '" + scene + "' --pose 0,0,1,0 --renderer cpu --out '" + unwritable + "'",
      unwritable);
  expect_bad_input(
      "scene map '" + scene + "' --resolution 0 --out '" + (dir_ / "m.png").string() + "'",
      "--resolution");
  EXPECT_FALSE(fs::exists(dir_ / "v.png"));
}

}  // namespace
