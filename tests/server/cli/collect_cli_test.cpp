// `skytopia collect`: flights recorded at 50 Hz into shards, resumable without losing or
// duplicating flights.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "tests/server/cli/cli_test_util.h"

namespace {

namespace fs = std::filesystem;
using skytopia::testing::Result;
using skytopia::testing::slurp;

class CollectCli : public skytopia::testing::CliTest {};

size_t shards_in(const fs::path& dir) {
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".tar";
  return n;
}

TEST_F(CollectCli, RecordsFlightsAndResumesAfterAnInterruption) {
  ASSERT_EQ(run("scene generate indoor-01").code, 0);
  const fs::path out = dir_ / "demos";
  const std::string cmd =
      "collect --scenes indoor-01 --renderer cpu --threads 2 --shard-flights 1 "
      "--out '" +
      out.string() + "' --per-scene ";
  Result r = run(cmd + "1");
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path first = out / "shards" / "000000.tar";
  ASSERT_TRUE(fs::exists(first)) << r.out << r.err;
  nlohmann::json manifest = nlohmann::json::parse(slurp(out / "manifest.json"));
  ASSERT_EQ(manifest["flights"].size(), 1u);
  const nlohmann::json& flight = manifest["flights"][0];
  EXPECT_EQ(flight["key"], "indoor-01/r0/0000");
  const size_t steps = flight["steps"];
  EXPECT_GT(steps, 50u);
  // One 64² frame per 50 Hz control step, after the .npy header.
  const size_t frame_bytes = flight["members"]["frames"][1];
  EXPECT_GT(frame_bytes, steps * 64 * 64 * 3);
  EXPECT_LT(frame_bytes, steps * 64 * 64 * 3 + 256);
  EXPECT_EQ(manifest["columns"].size(), 30u);
  EXPECT_EQ(manifest["image_size"], 64);
  const std::string before = slurp(first);

  // The shards read as docs/data.md shows, with the Python standard library and numpy.
  const std::string py = "/usr/bin/python3 '" SKYTOPIA_SHARD_READER "' '" + out.string() + "' > '" +
                         (dir_ / "py.txt").string() + "' 2>&1";
  ASSERT_EQ(std::system(py.c_str()), 0) << slurp(dir_ / "py.txt");
  const std::string listing = slurp(dir_ / "py.txt");
  EXPECT_NE(listing.find("indoor-01/r0/0000 success steps " + std::to_string(steps) + " frames " +
                         std::to_string(steps) + "x64x64x3"),
            std::string::npos)
      << listing;
  EXPECT_NE(listing.find("1 flights, " + std::to_string(steps) + " steps"), std::string::npos);

  // Interrupted for real: a run asked for many flights is killed once its second shard is on
  // disk, in the middle of a later flight. An open shard, as a kill leaves it, is added too.
  const fs::path second = out / "shards" / "000001.tar";
  const std::string bg = "SKYTOPIA_CACHE_DIR='" + (dir_ / "cache").string() +
                         "' '" SKYTOPIA_BIN "' " + cmd + "50 >/dev/null 2>&1 & pid=$!; " +
                         "for i in $(seq 600); do [ -e '" + second.string() +
                         "' ] && break; sleep 0.2; done; kill -9 $pid";
  ASSERT_EQ(std::system(bg.c_str()), 0);
  ASSERT_TRUE(fs::exists(second));
  { std::ofstream(out / "shards" / "000009.tar.tmp") << "partial"; }
  const size_t on_disk = shards_in(out / "shards");
  r = run(cmd + std::to_string(on_disk + 1));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(out / "shards" / "000009.tar.tmp"));
  EXPECT_EQ(slurp(first), before);  // the finished flight was not redone
  manifest = nlohmann::json::parse(slurp(out / "manifest.json"));
  ASSERT_EQ(manifest["flights"].size(), on_disk + 1);
  std::set<std::string> keys;
  for (const auto& f : manifest["flights"]) keys.insert(f["key"].get<std::string>());
  EXPECT_EQ(keys.size(), on_disk + 1);  // no flight twice
  EXPECT_EQ(manifest["rate_hz"], 50);

  // Already complete: nothing new is flown.
  r = run(cmd + std::to_string(on_disk + 1));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(on_disk + 1) + " flights"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("flew none"), std::string::npos) << r.out;

  // Another size into the same folder is refused, naming it; a DAgger round needs its checkpoint.
  r = run(cmd + "1 --image-size 32");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(out.string()), std::string::npos) << r.err;
  r = run(cmd + "1 --round 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--round"), std::string::npos) << r.err;
}

}  // namespace
