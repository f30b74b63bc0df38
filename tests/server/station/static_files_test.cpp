// Which file a request target names: decoding, refused paths, symlinks out of the root, and the
// plain good files, against a real folder tree.
#include "server/station/static_files.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace skytopia::server::station {
namespace {

namespace fs = std::filesystem;

class StaticFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path base = fs::path(::testing::TempDir()) / "static_files";
    fs::remove_all(base);
    root_ = base / "web";
    fs::create_directories(root_ / "assets");
    fs::create_directories(base / "outside");
    std::ofstream(root_ / "index.html") << "<html>";
    std::ofstream(root_ / "assets" / "app.js") << "js";
    std::ofstream(root_ / "assets" / "index.html") << "sub";
    std::ofstream(root_ / "%2e%2e") << "a file named %2e%2e";
    std::ofstream(base / "outside" / "secret.txt") << "secret";
    fs::create_symlink(base / "outside" / "secret.txt", root_ / "leak.txt");
    fs::create_symlink(base / "outside", root_ / "out");
    fs::create_symlink(root_ / "assets" / "app.js", root_ / "alias.js");
  }
  std::optional<std::string> get(std::string_view target) {
    return static_file(root_.string(), target);
  }
  std::string in_root(const std::string& relative) {
    return fs::canonical(root_ / relative).string();
  }
  fs::path root_;
};

TEST_F(StaticFiles, ServesFilesUnderTheRoot) {
  EXPECT_EQ(get("/"), in_root("index.html"));
  EXPECT_EQ(get("/index.html?v=3"), in_root("index.html"));
  EXPECT_EQ(get("/assets/app.js"), in_root("assets/app.js"));
  EXPECT_EQ(get("/assets/"), in_root("assets/index.html"));
  EXPECT_EQ(get("/assets/app%2Ejs"), in_root("assets/app.js"));  // decoded once
  EXPECT_EQ(get("/alias.js"), in_root("assets/app.js"));         // a symlink within the root
  EXPECT_EQ(get("/%252e%252e"), in_root("%2e%2e"));              // double-encoded: a literal name
  EXPECT_EQ(get("/missing.css"), std::nullopt);
  EXPECT_EQ(get("/assets"), std::nullopt);  // a folder is no file
}

TEST_F(StaticFiles, NeverLeavesTheRoot) {
  for (const char* target :
       {"//etc/passwd", "///etc/passwd", "/../outside/secret.txt",
        "/assets/../../outside/secret.txt", "/..", "/%2e%2e/outside/secret.txt",
        "/%2E%2E/outside/secret.txt", "/..%2foutside", "/assets%2f..%2f..%2foutside%2fsecret.txt",
        "/..\\outside\\secret.txt", "/assets\\app.js", "/%5c..%5coutside", "/index.html%00.png",
        "/leak.txt", "/out/secret.txt", "/%", "/%zz", "/a%2"})
    EXPECT_EQ(get(target), std::nullopt) << target;
  EXPECT_EQ(get("/" + std::string(5000, 'a')), std::nullopt);
  EXPECT_EQ(get(std::string(100, '/') + "etc/passwd"), std::nullopt);
  EXPECT_EQ(static_file((root_ / "no-such-root").string(), "/index.html"), std::nullopt);
}

TEST(PercentDecode, DecodesEachEscapeOnceAndRefusesMalformedOnes) {
  EXPECT_EQ(percent_decode("a%20b%2F%2fc"), "a b//c");
  EXPECT_EQ(percent_decode("%252e"), "%2e");
  EXPECT_EQ(percent_decode("plain"), "plain");
  EXPECT_EQ(percent_decode("%41%4a%4A"), "AJJ");
  EXPECT_EQ(percent_decode("%"), std::nullopt);
  EXPECT_EQ(percent_decode("%4"), std::nullopt);
  EXPECT_EQ(percent_decode("%g1"), std::nullopt);
  EXPECT_EQ(percent_decode("%00"), std::string(1, '\0'));
}

}  // namespace
}  // namespace skytopia::server::station
