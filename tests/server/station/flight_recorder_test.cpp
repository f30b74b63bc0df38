// The recorder's bookkeeping over a real store: every step and frame of a flight lands in its
// row with its end; two flights at once keep apart; a write the store refuses stops that flight
// once (reported, nothing more written) and leaves the others recording.
#include "server/station/flight_recorder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/error.h"

namespace skytopia::server::station {
namespace {

namespace fs = std::filesystem;

class FlightRecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = ::testing::TempDir() + "flight_recorder_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".db";
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path_ + suffix);
    store_ = std::make_unique<EpisodeStore>(path_);
    recorder_ = std::make_unique<FlightRecorder>(
        store_.get(), [this](const std::string& flight, const std::string& why) {
          failures_.emplace_back(flight, why);
        });
  }
  int64_t begin(const std::string& agent) {
    return store_->begin({"{}", "indoor-01/0001", "indoor-01", agent, "point", 1, ""});
  }
  void fly(const std::string& flight, int first, int count) {
    for (int i = first; i < first + count; ++i) {
      Telemetry t;
      t.flight = flight;
      t.step = i;
      t.time = i * 0.02;
      t.position = {0.1f * i, 2.f, 1.f};
      t.command_vx = 0.5f;
      recorder_->step(t);
    }
  }
  void frame(const std::string& flight, int step) {
    recorder_->frame(
        {flight, step, 4, 4, 0, std::make_shared<const std::vector<uint8_t>>(3, uint8_t(step))});
  }

  std::string path_;
  std::unique_ptr<EpisodeStore> store_;
  std::unique_ptr<FlightRecorder> recorder_;
  std::vector<std::pair<std::string, std::string>> failures_;
};

TEST_F(FlightRecorderTest, AFlightLandsInItsRowWithItsEnd) {
  const int64_t a = begin("expert"), b = begin("goal-follower");
  recorder_->started("f1", a);
  recorder_->started("f2", b);
  fly("f1", 0, 120);
  fly("f2", 0, 30);
  frame("f1", 10);
  // Whole batches are written as they fill; the rest waits for the end.
  EXPECT_EQ(store_->steps(a).size(), 2 * FlightRecorder::kStepsPerWrite);
  EXPECT_TRUE(store_->steps(b).empty());
  recorder_->ended("f1", "ended", R"({"termination":"success"})");
  recorder_->ended("f2", "error", R"({"op":"error","message":"agent failed"})");
  fly("f3", 0, 10);  // a flight the recorder was never told of is not recorded

  const std::optional<EpisodeRow> ra = store_->episode(a), rb = store_->episode(b);
  EXPECT_EQ(ra->state, "complete");
  EXPECT_EQ(ra->termination, "success");
  EXPECT_EQ(ra->steps, 120);
  EXPECT_EQ(ra->frames, 1);
  EXPECT_EQ(store_->frame(a, 10), std::vector<uint8_t>(3, 10));
  EXPECT_FLOAT_EQ(store_->steps(a)[119].position[0], 11.9f);
  EXPECT_EQ(rb->termination, "error");
  EXPECT_EQ(rb->steps, 30);
  EXPECT_EQ(rb->result_json, R"({"op":"error","message":"agent failed"})");
  EXPECT_TRUE(failures_.empty());
  EXPECT_EQ(recorder_->unfinished(), 0u);
}

TEST_F(FlightRecorderTest, AWriteTheStoreRefusesStopsThatFlightOnce) {
  // A row already finished refuses every write, as a full disk refuses them.
  const int64_t refused = begin("expert"), fine = begin("goal-follower");
  store_->finish(refused, "success", "{}");
  recorder_->started("f1", refused);
  recorder_->started("f2", fine);
  fly("f1", 0, 200);
  frame("f1", 60);
  fly("f2", 0, 200);
  ASSERT_EQ(failures_.size(), 1u);  // the first batch of f1, and nothing after it
  EXPECT_EQ(failures_[0].first, "f1");
  EXPECT_NE(failures_[0].second.find("episode " + std::to_string(refused)), std::string::npos)
      << failures_[0].second;

  recorder_->ended("f1", "error", R"({"op":"error","message":"recording failed"})");
  recorder_->ended("f2", "ended", R"({"termination":"collision"})");
  EXPECT_EQ(failures_.size(), 2u);  // its end could not be written either
  EXPECT_EQ(recorder_->unfinished(), 1u);
  EXPECT_EQ(store_->episode(fine)->steps, 200);
  EXPECT_EQ(store_->episode(fine)->termination, "collision");
  EXPECT_EQ(store_->episode(refused)->steps, 0);
  EXPECT_EQ(store_->episode(refused)->termination, "success");  // as it was
}

}  // namespace
}  // namespace skytopia::server::station
