// Demonstration folders: flights are written whole, listed, read back, and an interrupted write
// leaves nothing a resumed run would count.
#include "engine/eval/demonstrations.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/core/error.h"

namespace skytopia::eval {
namespace {

namespace fs = std::filesystem;

Flight small_flight(const std::string& scene, int index, int steps) {
  Flight f;
  f.episode.episode_id = scene + "/" + std::to_string(index);
  f.episode.scene_id = scene;
  f.episode.geodesic_distance = 3.f;
  f.index = index;
  f.outcome.termination = Termination::kSuccess;
  for (int t = 0; t < steps; ++t) {
    std::array<float, kDemoColumns> row{};
    for (int c = 0; c < kDemoColumns; ++c) row[c] = static_cast<float>(t * 100 + c);
    f.steps.push_back(row);
    f.frames.push_back({0xFF, 0xD8, static_cast<uint8_t>(t)});
  }
  f.goal_view = {0xFF, 0xD8};
  return f;
}

fs::path fresh(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / name;
  fs::remove_all(d);
  return d;
}

TEST(Demonstrations, WriteListAndRead) {
  const fs::path d = fresh("demos_write");
  DemoWriter w(d.string());
  EXPECT_FALSE(w.done("indoor-01", 0));
  w.write_flight(small_flight("indoor-01", 0, 5));
  w.write_flight(small_flight("indoor-01", 1, 3));
  w.mark_failed("indoor-01", 2, "collision");
  w.write_manifest();
  EXPECT_TRUE(w.done("indoor-01", 0));
  EXPECT_TRUE(w.done("indoor-01", 2));  // failed: skipped on resume
  EXPECT_EQ(w.flights("indoor-01"), 2);
  const std::vector<FlightInfo> all = list_flights(d.string());
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].episode_id, "indoor-01/0");
  EXPECT_EQ(all[0].steps, 5);
  const FlightSteps s = read_steps(all[0]);
  ASSERT_EQ(s.rows, 5);
  EXPECT_EQ(s.at(3, 7), 307.f);
  EXPECT_TRUE(fs::exists(frame_path(all[0], 4)));
  EXPECT_FALSE(fs::exists(frame_path(all[0], 5)));
  EXPECT_TRUE(fs::exists(d / "manifest.json"));
}

TEST(Demonstrations, AnInterruptedFlightIsNotCountedAndIsCleanedUp) {
  const fs::path d = fresh("demos_resume");
  {
    DemoWriter w(d.string());
    w.write_flight(small_flight("urban-01", 0, 2));
  }
  // What a kill in the middle of write_flight leaves: a temporary folder without flight.json.
  fs::create_directories(d / "urban-01" / "0001.tmp" / "frames");
  std::ofstream(d / "urban-01" / "0001.tmp" / "steps.f32") << "partial";
  DemoWriter again(d.string());
  EXPECT_FALSE(fs::exists(d / "urban-01" / "0001.tmp"));
  EXPECT_FALSE(again.done("urban-01", 1));
  EXPECT_TRUE(again.done("urban-01", 0));
  EXPECT_EQ(list_flights(d.string()).size(), 1u);
}

TEST(Demonstrations, ATruncatedStepsFileIsAnError) {
  const fs::path d = fresh("demos_truncated");
  DemoWriter w(d.string());
  w.write_flight(small_flight("urban-02", 0, 2));
  const FlightInfo f = list_flights(d.string())[0];
  fs::resize_file(fs::path(f.dir) / "steps.f32", 100);
  EXPECT_THROW(read_steps(f), core::InputError);
}

}  // namespace
}  // namespace skytopia::eval
