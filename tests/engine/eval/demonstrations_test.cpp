// Demonstration shards: flights are written into tar shards of .npy arrays, listed, read back; an
// interrupted shard leaves nothing a resumed run would count; other formats and sizes are refused.
#include "engine/eval/demonstrations.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"
#include "engine/eval/npy.h"

namespace skytopia::eval {
namespace {

namespace fs = std::filesystem;

Flight small_flight(const std::string& scene, int index, int steps, int size = 4) {
  Flight f;
  f.episode.episode_id = scene + "/" + std::to_string(index);
  f.episode.scene_id = scene;
  f.episode.geodesic_distance = 3.f;
  f.episode.subgoals = {{{1, 0, 1}, 0.f, 1.f}, {{2, 0, 1}, 0.5f, 2.f}};
  f.index = index;
  f.image_size = size;
  f.outcome.termination = Termination::kSuccess;
  f.recording.dart_sigma = 0.25f;
  f.recording.hold_steps = 60;
  f.recording.arrival_step = steps - 1;
  for (int t = 0; t < steps; ++t) {
    std::array<float, kDemoColumns> row{};
    for (int c = 0; c < kDemoColumns; ++c) row[c] = static_cast<float>(t * 100 + c);
    f.steps.push_back(row);
    for (int p = 0; p < size * size * 3; ++p) f.frames.push_back(static_cast<uint8_t>(t + p));
  }
  f.goal_views.assign(2 * size * size * 3, 7);
  f.depth.assign(static_cast<size_t>(steps) * size * size, 42);
  return f;
}

fs::path fresh(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / name;
  fs::remove_all(d);
  return d;
}

TEST(Demonstrations, WriteListAndRead) {
  const fs::path d = fresh("demos_write");
  {
    DemoWriter w(d.string(), 4, /*flights_per_shard=*/2);
    EXPECT_FALSE(w.done(flight_key("indoor-01", 0, 0)));
    w.write_flight(small_flight("indoor-01", 0, 5));
    w.write_flight(small_flight("indoor-01", 1, 3));  // fills the first shard
    Flight collided = small_flight("indoor-01", 2, 2);
    collided.outcome.termination = Termination::kCollision;
    collided.recording.round = 1;
    w.write_flight(collided);
    EXPECT_TRUE(w.done("indoor-01/r0/0000"));
    EXPECT_EQ(w.flights("indoor-01", 0), 2);
    EXPECT_EQ(w.flights("indoor-01", 1), 1);
    w.close();
  }
  EXPECT_TRUE(fs::exists(d / "shards" / "000000.tar"));
  EXPECT_TRUE(fs::exists(d / "shards" / "000001.tar"));
  const std::vector<FlightInfo> all = list_flights(d.string());
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].key, "indoor-01/r0/0000");
  EXPECT_EQ(all[2].key, "indoor-01/r1/0002");
  EXPECT_EQ(all[2].termination, "collision");  // kept, and marked
  EXPECT_EQ(all[0].episode_id, "indoor-01/0");
  EXPECT_EQ(all[0].steps, 5);
  EXPECT_EQ(all[0].image_size, 4);
  EXPECT_EQ(all[0].episode.subgoals.size(), 2u);
  EXPECT_FLOAT_EQ(all[0].recording.dart_sigma, 0.25f);
  EXPECT_EQ(all[0].recording.hold_steps, 60);
  const FlightSteps s = read_steps(all[0]);
  ASSERT_EQ(s.rows, 5);
  EXPECT_EQ(s.at(3, 7), 307.f);
  // The frames are a plain uint8 [T][S][S][3] array inside the shard.
  const ViewArray frames = locate_views(all[0], all[0].frames);
  EXPECT_EQ(frames.count, 5);
  TarMember third{"", frames.offset + 2 * 48, 48};
  const std::string bytes = read_member(all[0].shard, third);
  EXPECT_EQ(static_cast<uint8_t>(bytes[0]), 2);
  EXPECT_EQ(static_cast<uint8_t>(bytes[47]), 49);
  EXPECT_EQ(locate_views(all[0], all[0].goals).count, 2);
  EXPECT_EQ(locate_views(all[0], all[0].depth, 1).count, 5);
  EXPECT_THROW(locate_views(all[0], all[0].depth), core::InputError);  // not [n][S][S][3]

  const nlohmann::json manifest =
      core::parse_json(core::read_text_file((d / "manifest.json").string()), "manifest.json");
  EXPECT_EQ(manifest["version"], kDemoFormatVersion);
  EXPECT_EQ(manifest["image_size"], 4);
  EXPECT_EQ(manifest["columns"].size(), static_cast<size_t>(kDemoColumns));
  ASSERT_EQ(manifest["flights"].size(), 3u);
  EXPECT_EQ(manifest["flights"][0]["shard"], "shards/000000.tar");
  EXPECT_EQ(manifest["flights"][0]["members"]["frames"][0], all[0].frames.offset);
}

TEST(Demonstrations, AnInterruptedShardIsNotCountedAndIsCleanedUp) {
  const fs::path d = fresh("demos_resume");
  {
    DemoWriter w(d.string(), 4, 1);
    w.write_flight(small_flight("urban-01", 0, 2));
  }
  // What a kill before a shard is closed leaves: an open archive.
  std::ofstream(d / "shards" / "000001.tar.tmp") << "partial";
  DemoWriter again(d.string(), 4);
  EXPECT_FALSE(fs::exists(d / "shards" / "000001.tar.tmp"));
  EXPECT_FALSE(again.done("urban-01/r0/0001"));
  EXPECT_TRUE(again.done("urban-01/r0/0000"));
  EXPECT_EQ(list_flights(d.string()).size(), 1u);
}

TEST(Demonstrations, ADamagedShardIsAnErrorNamingIt) {
  const fs::path d = fresh("demos_truncated");
  {
    DemoWriter w(d.string(), 4);
    w.write_flight(small_flight("urban-02", 0, 2));
  }
  const fs::path shard = d / "shards" / "000000.tar";
  fs::resize_file(shard, 1500);
  try {
    list_flights(d.string());
    FAIL() << "a truncated shard was listed";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(shard.string()), std::string::npos) << e.what();
  }
}

TEST(Demonstrations, RefusesAnotherImageSizeAndTheOldFormat) {
  const fs::path d = fresh("demos_sizes");
  {
    DemoWriter w(d.string(), 4);
    w.write_flight(small_flight("urban-02", 0, 2));
  }
  EXPECT_THROW(DemoWriter(d.string(), 8), core::InputError);
  const fs::path old = fresh("demos_v1");
  fs::create_directories(old);
  std::ofstream(old / "manifest.json") << R"({"format": "skytopia-demos", "version": 1})";
  try {
    list_flights(old.string());
    FAIL() << "a version-1 folder was listed";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("version 1"), std::string::npos) << e.what();
  }
}

TEST(Npy, RoundTripsAndRefusesWhatItDoesNotHold) {
  const float values[6] = {1, 2, 3, 4, 5, 6};
  const std::string b = npy_bytes(kFloat32, {2, 3}, values);
  EXPECT_EQ(b.substr(1, 5), "NUMPY");
  EXPECT_EQ((b.size() - 6 * sizeof(float)) % 64, 0u);  // numpy aligns the elements to 64 bytes
  const NpyArray a = parse_npy(b, "a.npy");
  EXPECT_EQ(a.shape, (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(a.as<float>()[4], 5.f);
  const uint8_t bytes[3] = {1, 2, 3};
  EXPECT_EQ(parse_npy(npy_bytes(kUint8, {3}, bytes), "b.npy").shape, (std::vector<int64_t>{3}));
  EXPECT_THROW(parse_npy(b.substr(0, b.size() - 1), "short.npy"), core::InputError);
  std::string other = b;
  other.replace(other.find("<f4"), 3, "<f8");
  EXPECT_THROW(parse_npy(other, "f8.npy"), core::InputError);
  EXPECT_THROW(parse_npy("not an array", "x.npy"), core::InputError);
}

TEST(TarArchive, MembersRoundTripAndAChecksumErrorIsCaught) {
  const fs::path d = fresh("tar_roundtrip");
  fs::create_directories(d);
  const std::string path = (d / "a.tar").string();
  TarWriter w(path);
  const uint64_t at = w.add("x/one.json", "{}");
  w.add("x/two.bin", std::string(1000, 'z'));
  w.close();
  EXPECT_EQ(fs::file_size(path) % 512, 0u);
  const std::vector<TarMember> m = list_tar(path);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].name, "x/one.json");
  EXPECT_EQ(m[0].offset, at);
  EXPECT_EQ(read_member(path, m[1]), std::string(1000, 'z'));
  EXPECT_THROW(TarWriter((d / "b.tar").string()).add(std::string(101, 'n'), ""), core::InputError);
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);  // damage a header byte
  f.seekp(3);
  f.put('Q');
  f.close();
  EXPECT_THROW(list_tar(path), core::InputError);
}

}  // namespace
}  // namespace skytopia::eval
