#include "engine/scene/gaussian_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "engine/core/error.h"
#include "tests/engine/scene/io_test_util.h"

namespace skytopia::scene {
namespace {

using testing::expect_input_error;
using testing::temp_dir;
using testing::write_file;

const std::string kData = SKYTOPIA_TESTDATA_DIR;

TEST(GaussianIo, DispatchesOnTheExtension) {
  const GaussianCloud ply = read_gaussians(kData + "/inria-sh3-3027.ply");
  EXPECT_EQ(ply.size(), 3027u);
  EXPECT_EQ(ply.sh_degree, 3);
  const GaussianCloud splat = read_gaussians(kData + "/antimatter-5691.splat");
  EXPECT_EQ(splat.size(), 5691u);
  EXPECT_EQ(splat.sh_degree, 0);
}

TEST(GaussianIo, IgnoresTheExtensionsCase) {
  const std::string dir = temp_dir();
  std::filesystem::copy_file(kData + "/inria-sh3-3027.ply", dir + "/scene.PLY");
  std::filesystem::copy_file(kData + "/antimatter-5691.splat", dir + "/scene.Splat");
  EXPECT_EQ(read_gaussians(dir + "/scene.PLY").size(), 3027u);
  EXPECT_EQ(read_gaussians(dir + "/scene.Splat").size(), 5691u);
}

TEST(GaussianIo, RejectsUnknownExtensionsAndUnopenableFiles) {
  const std::string dir = temp_dir();
  const std::string xyz = dir + "/points.xyz";
  std::ofstream(xyz) << "1 2 3\n";
  try {
    read_gaussians(xyz);
    ADD_FAILURE() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), xyz + ": unknown extension '.xyz' (expected .ply or .splat)");
  }
  expect_input_error([&] { read_gaussians(dir + "/noext"); }, dir + "/noext",
                     "unknown extension ''");
  for (const char* name : {"/missing.ply", "/missing.splat"}) {
    expect_input_error([&] { read_gaussians(dir + name); }, dir + name, "cannot be opened");
  }
  std::filesystem::create_directory(dir + "/folder.ply");
  expect_input_error([&] { read_gaussians(dir + "/folder.ply"); }, dir + "/folder.ply",
                     "cannot be opened");
  std::ofstream(dir + "/empty.splat");
  expect_input_error([&] { read_gaussians(dir + "/empty.splat"); }, dir + "/empty.splat", "empty");
}

}  // namespace
}  // namespace skytopia::scene
