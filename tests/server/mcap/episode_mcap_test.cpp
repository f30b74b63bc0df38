#include "server/mcap/episode_mcap.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/core/error.h"
#include "server/mcap/flight_channels.h"
#include "tests/server/mcap/mcap_check.h"
#include "tests/server/mcap/sample_recording.h"

namespace skytopia::server::mcap {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::McapContents;
using testing::McapMessage;

// The log time of step k: its stored time, k × the control period in float as the station
// computes it, in ns.
uint64_t step_ns(int k) {
  return static_cast<uint64_t>(std::llround(testing::sample_step(k).time * 1e9));
}

class EpisodeMcapTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = ::testing::TempDir() + "episode_mcap_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
            std::to_string(getpid()) + ".db";
    remove_files();
  }
  void TearDown() override { remove_files(); }
  void remove_files() const {
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path_ + suffix);
  }

  // The recording written to memory and checked; fails the test on any problem.
  McapContents export_valid(const station::EpisodeStore& store, const Recording& r) {
    std::ostringstream out;
    McapWriter w(&out, {.chunk_size = 4096});
    write_recording(store, r, &w);
    summary_ = w.finish();
    std::vector<std::string> problems;
    McapContents c = testing::read_mcap(out.str(), &problems);
    for (const std::string& p : problems) ADD_FAILURE() << p;
    return c;
  }

  std::string path_;
  Summary summary_;
};

// Messages per topic, in file order.
std::map<std::string, std::vector<const McapMessage*>> by_topic(const McapContents& c) {
  std::map<std::string, std::vector<const McapMessage*>> out;
  for (const auto& [id, ch] : c.channels) out[ch.topic];
  for (const McapMessage& m : c.messages) out[c.channels.at(m.channel).topic].push_back(&m);
  return out;
}

std::vector<uint8_t> base64_decode(const std::string& text) {
  const std::string digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<uint8_t> out;
  uint32_t acc = 0;
  int bits = 0;
  for (char ch : text) {
    if (ch == '=') break;
    acc = acc << 6 | static_cast<uint32_t>(digits.find(ch));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<uint8_t>(acc >> bits & 0xFF));
    }
  }
  return out;
}

uint64_t timestamp_ns(const json& j) {
  return j.at("timestamp").at("sec").get<uint64_t>() * 1'000'000'000ull +
         j.at("timestamp").at("nsec").get<uint64_t>();
}

TEST_F(EpisodeMcapTest, AnEpisodeOnTheFlightChannels) {
  station::EpisodeStore store(path_);
  const int64_t id = testing::record_sample_run(&store, {.steps = 101, .frame_every = 4});
  const McapContents c = export_valid(store, episode_recording(store, id));

  auto topics = by_topic(c);
  ASSERT_EQ(topics.size(), kChannelKinds);
  // Steps 0..100; frames before steps 0, 4, ..., 100; the camera mount once on /tf.
  const std::map<std::string, size_t> want = {{"/camera", 26}, {"/pose", 101},
                                              {"/tf", 102},    {"/telemetry", 101},
                                              {"/goal", 1},    {"/planned_path", 1}};
  for (const auto& [topic, n] : want) {
    ASSERT_EQ(topics[topic].size(), n) << topic;
    EXPECT_EQ(topics[topic].front()->log_time, 0u) << topic;
  }
  EXPECT_EQ(topics["/pose"].back()->log_time, step_ns(100));
  EXPECT_EQ(topics["/camera"].back()->log_time, step_ns(100));
  EXPECT_EQ(topics["/camera"][1]->log_time, step_ns(4));
  for (size_t i = 1; i < c.messages.size(); ++i)
    EXPECT_LE(c.messages[i - 1].log_time, c.messages[i].log_time) << "message " << i;

  // Schemas and encodings are Foxglove's.
  for (const auto& [cid, ch] : c.channels) {
    EXPECT_EQ(ch.message_encoding, "json");
    EXPECT_EQ(c.schemas.at(ch.schema).encoding, "jsonschema");
    EXPECT_EQ(ch.metadata.at("episode"), std::to_string(id));
    EXPECT_EQ(ch.metadata.at("agent"), "expert");
    EXPECT_FALSE(json::parse(c.schemas.at(ch.schema).data).at("properties").empty());
  }
  const auto schema_of = [&](const std::string& topic) {
    for (const auto& [cid, ch] : c.channels)
      if (ch.topic == topic) return c.schemas.at(ch.schema).name;
    return std::string();
  };
  EXPECT_EQ(schema_of("/camera"), "foxglove.CompressedImage");
  EXPECT_EQ(schema_of("/pose"), "foxglove.PoseInFrame");
  EXPECT_EQ(schema_of("/tf"), "foxglove.FrameTransform");
  EXPECT_EQ(schema_of("/planned_path"), "foxglove.PosesInFrame");
  EXPECT_EQ(schema_of("/telemetry"), "skytopia.Telemetry");

  // Payloads carry the stored values, stamped with their log time.
  const json pose = json::parse(topics["/pose"][37]->data);
  const station::StepRow s = testing::sample_step(37);
  EXPECT_EQ(timestamp_ns(pose), step_ns(37));
  EXPECT_EQ(pose["frame_id"], "world");
  EXPECT_FLOAT_EQ(pose["pose"]["position"]["x"].get<float>(), s.position[0]);
  EXPECT_FLOAT_EQ(pose["pose"]["orientation"]["w"].get<float>(), s.orientation[0]);
  EXPECT_FLOAT_EQ(pose["pose"]["orientation"]["z"].get<float>(), s.orientation[3]);
  const json image = json::parse(topics["/camera"][3]->data);
  EXPECT_EQ(image["format"], "jpeg");
  EXPECT_EQ(image["frame_id"], "camera");
  EXPECT_EQ(base64_decode(image["data"]), testing::sample_frame(12, 300));
  const json telemetry = json::parse(topics["/telemetry"][10]->data);
  EXPECT_EQ(telemetry["step"], 10);
  EXPECT_FLOAT_EQ(telemetry["goal_distance"].get<float>(), testing::sample_step(10).goal_distance);
  const json goal = json::parse(topics["/goal"][0]->data);
  EXPECT_FLOAT_EQ(goal["pose"]["position"]["x"].get<float>(), 6.f);
  const json path = json::parse(topics["/planned_path"][0]->data);
  EXPECT_EQ(path["poses"].size(), 4u);
  // The camera looks along the body's x axis: its optical z is the body's forward.
  const json mount = json::parse(topics["/tf"][0]->data);
  EXPECT_EQ(mount["parent_frame_id"], "body");
  EXPECT_EQ(mount["child_frame_id"], "camera");
  const json& q = mount["rotation"];
  const Eigen::Quaternionf body_from_camera(q["w"], q["x"], q["y"], q["z"]);
  EXPECT_TRUE((body_from_camera * Eigen::Vector3f::UnitZ()).isApprox(Eigen::Vector3f::UnitX()));

  // The writer's summary agrees with the file.
  EXPECT_EQ(summary_.messages, c.messages.size());
  ASSERT_EQ(summary_.channels.size(), kChannelKinds);
  EXPECT_EQ(summary_.channels[0].topic, "/camera");
  EXPECT_EQ(summary_.channels[0].messages, 26u);
  EXPECT_EQ(summary_.last_log_time, step_ns(100));
}

TEST_F(EpisodeMcapTest, AComparisonPrefixesEachRunsTopicsWithItsAgent) {
  station::EpisodeStore store(path_);
  testing::record_sample_run(&store, {.agent = "bc", .steps = 10});  // not in the comparison
  const int64_t a = testing::record_sample_run(
      &store, {.agent = "expert", .comparison = "c1", .steps = 30, .frame_every = 0});
  testing::record_sample_run(&store, {.agent = "skytopia", .comparison = "c1", .steps = 20});
  const int64_t again = testing::record_sample_run(
      &store, {.agent = "expert", .comparison = "c1", .steps = 5, .finish = false});
  const Recording r = comparison_recording(store, "c1");
  ASSERT_EQ(r.runs.size(), 3u);
  EXPECT_EQ(r.runs[0].id, a);
  const McapContents c = export_valid(store, r);

  auto topics = by_topic(c);
  EXPECT_EQ(topics.size(), 3 * kChannelKinds);
  EXPECT_EQ(topics["/expert/pose"].size(), 30u);
  EXPECT_EQ(topics["/expert/camera"].size(), 0u);
  EXPECT_EQ(topics["/skytopia/pose"].size(), 20u);
  EXPECT_EQ(topics["/skytopia/camera"].size(), 10u);
  const std::string second = "/expert-" + std::to_string(again);
  EXPECT_EQ(topics[second + "/pose"].size(), 5u);
  EXPECT_EQ(topics[second + "/goal"].size(), 1u);
  EXPECT_EQ(topics.count("/bc/pose"), 0u);
  EXPECT_EQ(topics["/skytopia/pose"].back()->log_time, step_ns(19));
  EXPECT_EQ(topics["/expert/pose"].back()->log_time, step_ns(29));
  // One schema per kind, shared by the runs.
  EXPECT_EQ(c.schemas.size(), 5u);
}

TEST_F(EpisodeMcapTest, UnknownEpisodesAndComparisonsNameThemselves) {
  station::EpisodeStore store(path_);
  testing::record_sample_run(&store, {.comparison = "c1", .steps = 3});
  try {
    episode_recording(store, 99);
    ADD_FAILURE() << "no error for episode 99";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.input(), "episode 99");
    EXPECT_NE(e.problem().find(path_), std::string::npos);
  }
  for (const std::string cid : {"c2", ""}) {
    try {
      comparison_recording(store, cid);
      ADD_FAILURE() << "no error for comparison '" << cid << "'";
    } catch (const core::InputError& e) {
      EXPECT_EQ(e.input(), "comparison " + cid);
    }
  }
}

TEST_F(EpisodeMcapTest, AStepWithoutATimeNamesTheEpisode) {
  station::EpisodeStore store(path_);
  station::EpisodeInfo info;
  info.episode_json = eval::format_episode(testing::sample_recorded_episode());
  info.agent = "expert";
  const int64_t id = store.begin(info);
  station::StepRow bad = testing::sample_step(3);
  bad.time = std::numeric_limits<double>::quiet_NaN();
  store.add_steps(id, std::vector<station::StepRow>{testing::sample_step(2), bad});
  std::ostringstream out;
  McapWriter w(&out);
  try {
    write_recording(store, episode_recording(store, id), &w);
    ADD_FAILURE() << "no error for a NaN time";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.input(), "episode " + std::to_string(id));
    EXPECT_NE(e.problem().find("step 3"), std::string::npos) << e.problem();
  }
}

TEST_F(EpisodeMcapTest, AnUnreadableEpisodeJsonNamesTheEpisode) {
  station::EpisodeStore store(path_);
  station::EpisodeInfo info;
  info.episode_json = R"({"episode_id": 3})";
  const int64_t id = store.begin(info);
  std::ostringstream out;
  McapWriter w(&out);
  try {
    write_recording(store, episode_recording(store, id), &w);
    ADD_FAILURE() << "no error for a bad episode";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("episode " + std::to_string(id)), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace skytopia::server::mcap
