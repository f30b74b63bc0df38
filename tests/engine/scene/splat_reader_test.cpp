#include "engine/scene/splat_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "engine/core/error.h"
#include "tests/engine/scene/io_test_util.h"

namespace skytopia::scene {
namespace {

using testing::expect_activated;
using testing::expect_input_error;
using testing::temp_dir;
using testing::write_file;

// One 32-byte record as antimatter15's converter writes it (little endian floats).
std::string record(const std::array<float, 3>& position, const std::array<float, 3>& scale,
                   const std::array<uint8_t, 4>& rgba, const std::array<uint8_t, 4>& rot) {
  std::string out;
  for (const auto& floats : {position, scale}) {
    for (float f : floats) {
      char bytes[4];
      std::memcpy(bytes, &f, 4);
      out.append(bytes, 4);
    }
  }
  out.append(reinterpret_cast<const char*>(rgba.data()), 4);
  out.append(reinterpret_cast<const char*>(rot.data()), 4);
  return out;
}

TEST(SplatReader, ReadsTheRealAntimatterFile) {
  const GaussianCloud cloud =
      read_splat(std::string(SKYTOPIA_TESTDATA_DIR) + "/antimatter-5691.splat");
  ASSERT_EQ(cloud.size(), 5691u);
  EXPECT_EQ(cloud.sh_degree, 0);
  ASSERT_TRUE(cloud.consistent());
  expect_activated(cloud);
  for (size_t i = 0; i < cloud.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const float colour = 0.5f + kShC0 * cloud.sh_of(i)[c];
      ASSERT_GE(colour, -1e-5f) << i;
      ASSERT_LE(colour, 1.f + 1e-5f) << i;
    }
  }
}

TEST(SplatReader, DecodesEachField) {
  const std::string path = temp_dir() + "/two.splat";
  write_file(path, record({1, 2, 3}, {0.1f, 0.2f, 0.3f}, {255, 0, 128, 64}, {255, 128, 128, 128}) +
                       // w = 0.75, y = 0.5625 normalise to (0.8, 0, 0.6, 0): w comes first.
                       record({-4, 5, -6}, {1, 2, 3}, {10, 20, 30, 255}, {224, 128, 200, 128}));
  const GaussianCloud cloud = read_splat(path);
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_EQ(cloud.sh_degree, 0);
  EXPECT_EQ(cloud.positions[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(cloud.scales[0], Eigen::Vector3f(0.1f, 0.2f, 0.3f));  // linear, no exp
  EXPECT_EQ(cloud.positions[1], Eigen::Vector3f(-4, 5, -6));
  EXPECT_FLOAT_EQ(cloud.sh_of(0)[0], 0.5f / kShC0);
  EXPECT_FLOAT_EQ(cloud.sh_of(0)[1], -0.5f / kShC0);
  EXPECT_NEAR(0.5f + kShC0 * cloud.sh_of(0)[2], 128 / 255.f, 1e-6f);
  EXPECT_NEAR(0.5f + kShC0 * cloud.sh_of(1)[1], 20 / 255.f, 1e-6f);
  EXPECT_FLOAT_EQ(cloud.opacities[0], 64 / 255.f);
  EXPECT_FLOAT_EQ(cloud.opacities[1], 1.f);
  EXPECT_TRUE(cloud.rotations[0].isApprox(Eigen::Vector4f(1, 0, 0, 0)));
  EXPECT_TRUE(cloud.rotations[1].isApprox(Eigen::Vector4f(0.8f, 0, 0.6f, 0)));
}

TEST(SplatReader, RejectsBadFiles) {
  const std::string dir = temp_dir();
  const auto check = [&](const std::string& file, const std::string& bytes,
                         const std::string& fragment) {
    const std::string path = dir + "/" + file;
    write_file(path, bytes);
    expect_input_error([&] { read_splat(path); }, path, fragment);
  };
  const std::string good = record({0, 0, 0}, {1, 1, 1}, {0, 0, 0, 0}, {255, 128, 128, 128});
  check("empty.splat", "", "empty");
  check("long.splat", good + "x", "size 33 bytes is not a multiple of 32");
  check("short.splat", good.substr(0, 31), "size 31 bytes is not a multiple of 32");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  check("nan.splat", good + record({0, 0, 0}, {1, nan, 1}, {0, 0, 0, 0}, {255, 128, 128, 128}),
        "splat 1 scale y is NaN");
  check("inf.splat", record({0, 0, -inf}, {1, 1, 1}, {0, 0, 0, 0}, {255, 128, 128, 128}),
        "splat 0 position z is infinite");
  check("zero_rot.splat",
        good + good + record({0, 0, 0}, {1, 1, 1}, {0, 0, 0, 0}, {128, 128, 128, 128}),
        "splat 2 has a zero-length rotation");
  expect_input_error([&] { read_splat(dir + "/missing.splat"); }, dir + "/missing.splat",
                     "cannot be opened");
}

}  // namespace
}  // namespace skytopia::scene
