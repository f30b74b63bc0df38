#include "server/mcap/mcap_writer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "engine/core/error.h"
#include "tests/server/mcap/mcap_check.h"

namespace skytopia::server::mcap {
namespace {

namespace fs = std::filesystem;
using testing::McapContents;
using testing::read_mcap;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Checks `bytes` and fails the test with every problem found.
McapContents read_valid(const std::string& bytes) {
  std::vector<std::string> problems;
  McapContents c = read_mcap(bytes, &problems);
  for (const std::string& p : problems) ADD_FAILURE() << p;
  return c;
}

std::vector<std::string> problems_of(const std::string& bytes) {
  std::vector<std::string> problems;
  read_mcap(bytes, &problems);
  return problems;
}

// Two schemas, three channels (one without a schema, one that never gets a message), and
// messages in several small chunks, one channel's out of time order, one message empty.
struct Written {
  std::string bytes;
  Summary summary;
};

Written write_sample(size_t chunk_size) {
  std::ostringstream out;
  McapWriter w(&out, {.profile = "x-test", .library = "test", .chunk_size = chunk_size});
  const uint16_t a = w.add_schema("A", "jsonschema", R"({"type":"object"})");
  const uint16_t b = w.add_schema("B", "jsonschema", R"({"title":"B"})");
  const uint16_t pose = w.add_channel(a, "/pose", "json", {{"agent", "expert"}, {"k", ""}});
  const uint16_t raw = w.add_channel(0, "/raw", "json");
  w.add_channel(b, "/silent", "json");
  for (int i = 0; i < 40; ++i) {
    w.add_message(pose, 1'000'000'000ull + i * 20'000'000ull, R"({"i":)" + std::to_string(i) + "}");
    if (i % 3 == 0) w.add_message(raw, 5'000'000'000ull - i * 1000ull, i == 0 ? "" : "x");
  }
  Summary s = w.finish();
  return {out.str(), s};
}

TEST(McapWriterTest, RoundTripsThroughTheChecker) {
  const Written w = write_sample(200);
  const McapContents c = read_valid(w.bytes);
  EXPECT_EQ(c.profile, "x-test");
  EXPECT_EQ(c.library, "test");
  ASSERT_EQ(c.schemas.size(), 2u);
  EXPECT_EQ(c.schemas.at(1).name, "A");
  EXPECT_EQ(c.schemas.at(1).encoding, "jsonschema");
  EXPECT_EQ(c.schemas.at(2).data, R"({"title":"B"})");
  ASSERT_EQ(c.channels.size(), 3u);
  EXPECT_EQ(c.channels.at(1).topic, "/pose");
  EXPECT_EQ(c.channels.at(1).schema, 1);
  EXPECT_EQ(c.channels.at(1).metadata,
            (std::map<std::string, std::string>{{"agent", "expert"}, {"k", ""}}));
  EXPECT_EQ(c.channels.at(2).schema, 0);
  EXPECT_EQ(c.channels.at(3).message_encoding, "json");
  ASSERT_EQ(c.messages.size(), 40u + 14u);
  EXPECT_GT(c.chunks, 3u);

  // Messages keep their order, data and times; sequence counts per channel.
  std::vector<const testing::McapMessage*> pose, raw;
  for (const auto& m : c.messages) (m.channel == 1 ? pose : raw).push_back(&m);
  ASSERT_EQ(pose.size(), 40u);
  ASSERT_EQ(raw.size(), 14u);
  for (uint32_t i = 0; i < 40; ++i) {
    EXPECT_EQ(pose[i]->sequence, i);
    EXPECT_EQ(pose[i]->log_time, 1'000'000'000ull + i * 20'000'000ull);
    EXPECT_EQ(pose[i]->publish_time, pose[i]->log_time);
    EXPECT_EQ(pose[i]->data, R"({"i":)" + std::to_string(i) + "}");
  }
  EXPECT_EQ(raw[0]->data, "");
  EXPECT_EQ(raw[13]->log_time, 5'000'000'000ull - 39 * 1000ull);

  ASSERT_TRUE(c.has_statistics);
  EXPECT_EQ(c.statistics.message_count, 54u);
  EXPECT_EQ(c.statistics.chunk_count, c.chunks);
  EXPECT_EQ(c.statistics.message_start_time, 1'000'000'000ull);
  EXPECT_EQ(c.statistics.message_end_time, 5'000'000'000ull);
  EXPECT_EQ(c.statistics.channel_message_counts,
            (std::map<uint16_t, uint64_t>{{1, 40}, {2, 14}, {3, 0}}));

  // The writer's own summary says the same.
  EXPECT_EQ(w.summary.bytes, w.bytes.size());
  EXPECT_EQ(w.summary.messages, 54u);
  EXPECT_EQ(w.summary.chunks, c.chunks);
  ASSERT_EQ(w.summary.channels.size(), 3u);
  EXPECT_EQ(w.summary.channels[0].topic, "/pose");
  EXPECT_EQ(w.summary.channels[0].schema, "A");
  EXPECT_EQ(w.summary.channels[0].messages, 40u);
  EXPECT_EQ(w.summary.channels[0].first_log_time, 1'000'000'000ull);
  EXPECT_EQ(w.summary.channels[0].last_log_time, 1'000'000'000ull + 39 * 20'000'000ull);
  EXPECT_EQ(w.summary.channels[1].schema, "");
  EXPECT_EQ(w.summary.channels[1].first_log_time, 5'000'000'000ull - 39 * 1000ull);
  EXPECT_EQ(w.summary.channels[1].last_log_time, 5'000'000'000ull);
  EXPECT_EQ(w.summary.channels[2].messages, 0u);
}

TEST(McapWriterTest, OneChunkWhenItFits) {
  const Written w = write_sample(size_t{1} << 20);
  const McapContents c = read_valid(w.bytes);
  EXPECT_EQ(c.chunks, 1u);
  EXPECT_EQ(c.messages.size(), 54u);
}

TEST(McapWriterTest, AFileWithoutMessagesIsValid) {
  std::ostringstream out;
  McapWriter w(&out);
  w.add_schema("A", "jsonschema", "{}");
  const Summary s = w.finish();
  const McapContents c = read_valid(out.str());
  EXPECT_EQ(c.messages.size(), 0u);
  EXPECT_EQ(c.schemas.size(), 1u);
  EXPECT_EQ(s.messages, 0u);
  EXPECT_EQ(c.statistics.message_start_time, 0u);

  std::ostringstream empty;
  McapWriter nothing(&empty);
  nothing.finish();
  EXPECT_EQ(read_valid(empty.str()).chunks, 0u);
}

// The checker finds damage: a flipped byte in a chunk, a truncated file, a moved summary.
TEST(McapWriterTest, TheCheckerCatchesDamage) {
  const std::string good = write_sample(200).bytes;
  ASSERT_TRUE(problems_of(good).empty());

  std::string flipped = good;
  const size_t in_first_chunk = good.find(R"({"i":0})");
  ASSERT_NE(in_first_chunk, std::string::npos);
  flipped[in_first_chunk + 5] = '7';
  EXPECT_FALSE(problems_of(flipped).empty());

  EXPECT_FALSE(problems_of(good.substr(0, good.size() - 1)).empty());
  EXPECT_FALSE(problems_of(good.substr(0, good.size() / 2) + good.substr(good.size() - 8)).empty());

  // The footer's summary_start, off by one.
  std::string moved = good;
  const size_t summary_start_at = good.size() - 8 - 20;
  ++moved[summary_start_at];
  EXPECT_FALSE(problems_of(moved).empty());
}

TEST(McapWriterTest, RefusesIdsThatWereNeverGiven) {
  std::ostringstream out;
  McapWriter w(&out);
  EXPECT_THROW(w.add_channel(1, "/a", "json"), core::InternalError);
  const uint16_t c = w.add_channel(0, "/a", "json");
  EXPECT_THROW(w.add_message(c + 1, 0, "{}"), core::InternalError);
  EXPECT_THROW(w.add_message(0, 0, "{}"), core::InternalError);
  w.finish();
  EXPECT_THROW(w.add_message(c, 0, "{}"), core::InternalError);
}

class McapFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("mcap_file_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  size_t files_in_dir() const {
    return static_cast<size_t>(std::distance(fs::directory_iterator(dir_), {}));
  }
  fs::path dir_;
};

TEST_F(McapFileTest, WritesTheFileAndNothingElse) {
  const fs::path path = dir_ / "run.mcap";
  const Summary s = write_mcap_file(
      path.string(), [](McapWriter& w) { w.add_message(w.add_channel(0, "/a", "json"), 7, "{}"); });
  const std::string bytes = slurp(path);
  EXPECT_EQ(s.bytes, bytes.size());
  EXPECT_EQ(read_valid(bytes).messages.size(), 1u);
  EXPECT_EQ(files_in_dir(), 1u);
}

TEST_F(McapFileTest, AFailedExportKeepsTheOldFile) {
  const fs::path path = dir_ / "run.mcap";
  std::ofstream(path) << "the old one";
  EXPECT_THROW(write_mcap_file(path.string(),
                               [](McapWriter& w) {
                                 w.add_channel(0, "/a", "json");
                                 throw std::runtime_error("the store went away");
                               }),
               std::runtime_error);
  EXPECT_EQ(slurp(path), "the old one");
  EXPECT_EQ(files_in_dir(), 1u) << "the temporary file was left behind";
}

TEST_F(McapFileTest, AnUnwritablePathNamesIt) {
  for (const fs::path& path : {dir_ / "no_folder" / "run.mcap", dir_}) {
    try {
      write_mcap_file(path.string(), [](McapWriter&) {});
      ADD_FAILURE() << "no error for " << path;
    } catch (const core::InputError& e) {
      EXPECT_EQ(e.input(), path.string());
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
  EXPECT_EQ(files_in_dir(), 0u);
}

}  // namespace
}  // namespace skytopia::server::mcap
