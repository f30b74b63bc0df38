// Shared by the scene reader tests: a fresh folder per test, file writing, and the check that an
// error follows the error policy (a core::InputError, "<path>: <problem>", on one line).
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "engine/core/error.h"
#include "engine/scene/gaussian_cloud.h"

namespace skytopia::scene::testing {

/// An empty folder unique to the running test.
inline std::string temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::path(::testing::TempDir()) /
                   ("sky_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
                    std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

inline void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

/// Expects `f` to throw a one-line core::InputError that starts with `source` and mentions
/// `fragment`.
inline void expect_input_error(const std::function<void()>& f, const std::string& source,
                               const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "expected an InputError containing \"" << fragment << "\"";
  } catch (const core::InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(source + ": ", 0), 0u) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

/// Expects every Gaussian to hold activated values: finite means, opacities in [0, 1], unit
/// quaternions and positive finite scales. Stops at the first one that does not.
inline void expect_activated(const GaussianCloud& cloud) {
  for (size_t i = 0; i < cloud.size(); ++i) {
    ASSERT_TRUE(cloud.positions[i].allFinite()) << i;
    ASSERT_GE(cloud.opacities[i], 0.f) << i;
    ASSERT_LE(cloud.opacities[i], 1.f) << i;
    ASSERT_NEAR(cloud.rotations[i].norm(), 1.f, 1e-5f) << i;
    ASSERT_TRUE((cloud.scales[i].array() > 0.f).all() && cloud.scales[i].allFinite()) << i;
  }
}

}  // namespace skytopia::scene::testing
