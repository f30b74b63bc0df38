// The main of every test binary. It gives each test process a scratch folder of its own and points
// ::testing::TempDir() there (through TEST_TMPDIR), so tests that CTest runs side by side never
// write the same path. The folder is removed when the tests end.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  std::string dir = (std::filesystem::temp_directory_path() / "sky_test_XXXXXX").string();
  if (mkdtemp(dir.data()) == nullptr) {
    std::perror(("cannot make a scratch folder " + dir).c_str());
    return 1;
  }
  setenv("TEST_TMPDIR", dir.c_str(), 1);
  const int rc = RUN_ALL_TESTS();
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  return rc;
}
