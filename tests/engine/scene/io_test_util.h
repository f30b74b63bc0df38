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

}  // namespace skytopia::scene::testing
