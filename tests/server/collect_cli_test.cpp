// `skytopia collect`: expert flights recorded at 50 Hz, resumable without losing or duplicating
// flights.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "tests/server/cli_test_util.h"

namespace {

namespace fs = std::filesystem;
using skytopia::testing::Result;
using skytopia::testing::slurp;

class CollectCli : public skytopia::testing::CliTest {};

TEST_F(CollectCli, RecordsFlightsAndResumesAfterAnInterruption) {
  ASSERT_EQ(run("scene generate indoor-01").code, 0);
  const fs::path out = dir_ / "demos";
  const std::string cmd = "collect --scenes indoor-01 --renderer cpu --threads 2 --out '" +
                          out.string() + "' --per-scene ";
  Result r = run(cmd + "1");
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path first = out / "indoor-01" / "0000";
  ASSERT_TRUE(fs::exists(first / "flight.json")) << r.out << r.err;
  const nlohmann::json flight = nlohmann::json::parse(slurp(first / "flight.json"));
  EXPECT_EQ(flight["termination"], "success");
  const size_t steps = flight["steps"];
  EXPECT_GT(steps, 50u);
  EXPECT_EQ(fs::file_size(first / "steps.f32"), steps * 24 * sizeof(float));
  size_t frames = 0;
  for (const auto& e : fs::directory_iterator(first / "frames")) frames += e.is_regular_file();
  EXPECT_EQ(frames, steps);  // one 50 Hz frame per control step
  EXPECT_TRUE(fs::exists(first / "goal.jpg"));
  const std::string before = slurp(first / "steps.f32");

  // Interrupted for real: a run asked for many flights is killed once its second flight is on
  // disk, in the middle of a later one. A temporary folder, as a kill while a flight is being
  // written leaves it, is added too.
  const fs::path second = out / "indoor-01" / "0001" / "flight.json";
  const std::string bg = "SKYTOPIA_CACHE_DIR='" + (dir_ / "cache").string() +
                         "' '" SKYTOPIA_BIN "' " + cmd + "50 >/dev/null 2>&1 & pid=$!; " +
                         "for i in $(seq 600); do [ -e '" + second.string() +
                         "' ] && break; sleep 0.2; done; kill -9 $pid";
  ASSERT_EQ(std::system(bg.c_str()), 0);
  ASSERT_TRUE(fs::exists(second));
  fs::create_directories(out / "indoor-01" / "0009.tmp" / "frames");
  size_t on_disk = 0;
  for (const auto& e : fs::directory_iterator(out / "indoor-01"))
    on_disk += fs::exists(e.path() / "flight.json");
  r = run(cmd + std::to_string(on_disk + 1));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(out / "indoor-01" / "0009.tmp"));
  EXPECT_EQ(slurp(first / "steps.f32"), before);  // the finished flight was not redone
  const nlohmann::json manifest = nlohmann::json::parse(slurp(out / "manifest.json"));
  ASSERT_EQ(manifest["flights"].size(), on_disk + 1);
  std::set<std::string> ids;
  for (const auto& f : manifest["flights"]) ids.insert(f["episode_id"].get<std::string>());
  EXPECT_EQ(ids.size(), on_disk + 1);  // no flight twice
  EXPECT_EQ(manifest["rate_hz"], 50);
  EXPECT_EQ(manifest["columns"].size(), 24u);

  // Already complete: nothing new is flown.
  r = run(cmd + std::to_string(on_disk + 1));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(on_disk + 1) + " flights"), std::string::npos) << r.out;
}

}  // namespace
