#include "server/station/episode_store.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <thread>

#include "engine/core/error.h"

namespace skytopia::server::station {
namespace {

namespace fs = std::filesystem;

// A database file of its own for every test, with its WAL and shared-memory files removed.
class EpisodeStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = ::testing::TempDir() + "episode_store_" + info->name() + "_" +
            std::to_string(getpid()) + ".db";
    remove_files();
  }
  void TearDown() override { remove_files(); }

  void remove_files() const {
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path_ + suffix);
  }

  std::string path_;
};

EpisodeInfo make_info(const std::string& scene, const std::string& agent, const std::string& mode) {
  EpisodeInfo info;
  info.episode_id = scene + "/" + agent + "/" + mode;
  info.scene_id = scene;
  info.agent = agent;
  info.mode = mode;
  info.seed = 42;
  info.episode_json = R"({"scene":")" + scene + R"(","start":[0,0,1.5],"goal":[4,2,1.5]})";
  return info;
}

// Values that use the whole float mantissa, so a round trip through anything but float→double→
// float would show.
StepRow make_step(int i) {
  StepRow s;
  s.step = i;
  s.time = i * 0.02 + 1e-9;
  const float t = static_cast<float>(i) * 0.0137f + 0.1f;
  s.position[0] = std::sin(t) * 7.3f;
  s.position[1] = std::cos(t) * -3.1f;
  s.position[2] = 1.5f + t / 3.f;
  s.orientation[0] = std::cos(t / 2);
  s.orientation[1] = 0.f;
  s.orientation[2] = -1e-7f * t;
  s.orientation[3] = std::sin(t / 2);
  s.velocity[0] = t / 7.f;
  s.velocity[1] = -t / 11.f;
  s.velocity[2] = std::numeric_limits<float>::denorm_min();
  s.command[0] = 1.f / 3.f;
  s.command[1] = -t / 13.f;
  s.command[2] = std::nextafter(0.5f, 1.f);
  s.clearance = 0.31f + t;
  s.goal_distance = 12.f - t;
  return s;
}

std::vector<StepRow> make_steps(int first, int count) {
  std::vector<StepRow> steps;
  for (int i = first; i < first + count; ++i) steps.push_back(make_step(i));
  return steps;
}

void expect_same_step(const StepRow& got, const StepRow& want) {
  EXPECT_EQ(got.step, want.step);
  EXPECT_EQ(got.time, want.time);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(got.position[k], want.position[k]) << "step " << want.step;
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(got.orientation[k], want.orientation[k]) << "step " << want.step;
  }
  for (int k = 0; k < 3; ++k) EXPECT_EQ(got.velocity[k], want.velocity[k]) << "step " << want.step;
  for (int k = 0; k < 3; ++k) EXPECT_EQ(got.command[k], want.command[k]) << "step " << want.step;
  EXPECT_EQ(got.clearance, want.clearance) << "step " << want.step;
  EXPECT_EQ(got.goal_distance, want.goal_distance) << "step " << want.step;
}

// A JPEG-like blob whose length and bytes depend on the step, zero bytes included.
std::vector<uint8_t> make_frame(int step) {
  std::vector<uint8_t> jpeg = {0xFF, 0xD8, 0x00};
  for (int i = 0; i < 200 + step * 7; ++i) jpeg.push_back(static_cast<uint8_t>(i * 31 + step));
  jpeg.push_back(0xFF);
  jpeg.push_back(0xD9);
  return jpeg;
}

std::vector<int64_t> ids(const std::vector<EpisodeRow>& rows) {
  std::vector<int64_t> out;
  for (const EpisodeRow& r : rows) out.push_back(r.id);
  return out;
}

// Runs `sql` on the file directly, as another program would.
void raw_exec(const std::string& path, const char* sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_close(db);
}

// The InputError that opening `path` throws (fails the test when none is thrown).
std::optional<core::InputError> open_error(
    const std::string& path, EpisodeStore::Access access = EpisodeStore::Access::kReadWrite) {
  try {
    EpisodeStore store(path, access);
  } catch (const core::InputError& e) {
    return e;
  }
  ADD_FAILURE() << "opening " << path << " did not throw";
  return std::nullopt;
}

TEST_F(EpisodeStoreTest, RecordsAWholeFlight) {
  EpisodeStore store(path_);
  EXPECT_EQ(store.recovered_incomplete(), 0);
  EpisodeInfo info = make_info("indoor-01", "skytopia", "point");
  info.seed = 0xFEDCBA9876543210ull;  // above INT64_MAX, stored by its bit pattern
  const int64_t id = store.begin(info);

  std::optional<EpisodeRow> row = store.episode(id);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->state, "in_flight");
  EXPECT_EQ(row->steps, 0);
  EXPECT_TRUE(row->termination.empty());
  EXPECT_TRUE(row->finished_at.empty());
  ASSERT_EQ(row->started_at.size(), std::string("2024-01-02T03:04:05.678Z").size());
  EXPECT_EQ(row->started_at[10], 'T');
  EXPECT_EQ(row->started_at.back(), 'Z');

  const std::vector<StepRow> steps = make_steps(0, 346);
  for (size_t first = 0; first < steps.size(); first += 50) {
    const size_t n = std::min<size_t>(50, steps.size() - first);
    store.add_steps(id, std::span(steps).subspan(first, n));
  }
  for (int step = 0; step < 346; step += 2) store.add_frame(id, step, make_frame(step));
  const std::string result = R"({"termination":"success","spl":0.87})";
  store.finish(id, "success", result);

  row = store.episode(id);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->id, id);
  EXPECT_EQ(row->state, "complete");
  EXPECT_EQ(row->termination, "success");
  EXPECT_EQ(row->result_json, result);
  EXPECT_EQ(row->steps, 346);
  EXPECT_EQ(row->frames, 173);
  EXPECT_FALSE(row->finished_at.empty());
  EXPECT_GE(row->finished_at, row->started_at);
  EXPECT_EQ(row->info.episode_id, info.episode_id);
  EXPECT_EQ(row->info.scene_id, info.scene_id);
  EXPECT_EQ(row->info.agent, info.agent);
  EXPECT_EQ(row->info.mode, info.mode);
  EXPECT_EQ(row->info.seed, info.seed);
  EXPECT_EQ(row->info.episode_json, info.episode_json);

  const std::vector<EpisodeRow> rows = store.list();
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].id, id);
  EXPECT_EQ(rows[0].state, "complete");
  EXPECT_EQ(rows[0].steps, 346);
  EXPECT_EQ(rows[0].frames, 173);

  const std::vector<StepRow> stored = store.steps(id);
  ASSERT_EQ(stored.size(), steps.size());
  for (size_t i = 0; i < steps.size(); ++i) expect_same_step(stored[i], steps[i]);

  EXPECT_EQ(store.frame(id, 10), make_frame(10));
  EXPECT_EQ(store.frame(id, 344), make_frame(344));
  EXPECT_FALSE(store.frame(id, 11));
  EXPECT_FALSE(store.frame(id + 1, 10));
  std::vector<int> want_frame_steps;
  for (int step = 0; step < 346; step += 2) want_frame_steps.push_back(step);
  EXPECT_EQ(store.frame_steps(id), want_frame_steps);

  EXPECT_FALSE(store.episode(id + 1));
  EXPECT_TRUE(store.steps(id + 1).empty());
}

TEST_F(EpisodeStoreTest, RoundTripsNonFiniteFloatsAndEmptyFrames) {
  EpisodeStore store(path_);
  const int64_t id = store.begin(make_info("urban-03", "bc", "free"));
  StepRow s = make_step(0);
  s.goal_distance = std::numeric_limits<float>::quiet_NaN();  // SQLite stores a NaN as NULL
  s.clearance = std::numeric_limits<float>::infinity();
  s.velocity[0] = -std::numeric_limits<float>::infinity();
  store.add_steps(id, std::span(&s, 1));
  store.add_frame(id, 0, {});

  const std::vector<StepRow> stored = store.steps(id);
  ASSERT_EQ(stored.size(), 1u);
  EXPECT_TRUE(std::isnan(stored[0].goal_distance));
  EXPECT_EQ(stored[0].clearance, s.clearance);
  EXPECT_EQ(stored[0].velocity[0], s.velocity[0]);
  EXPECT_EQ(stored[0].position[0], s.position[0]);
  std::optional<std::vector<uint8_t>> frame = store.frame(id, 0);
  ASSERT_TRUE(frame);
  EXPECT_TRUE(frame->empty());
}

TEST_F(EpisodeStoreTest, RefusesWritesThatBreakTheRecorderProtocol) {
  EpisodeStore store(path_);
  const int64_t id = store.begin(make_info("indoor-01", "skytopia", "point"));
  store.add_steps(id, make_steps(0, 10));

  // A batch whose last step repeats step 9 is refused whole: its new steps are not kept either.
  std::vector<StepRow> batch = make_steps(10, 5);
  batch.push_back(make_step(9));
  EXPECT_THROW(store.add_steps(id, batch), core::InternalError);
  EXPECT_EQ(store.episode(id)->steps, 10);
  store.add_steps(id, make_steps(10, 10));  // and the store still works afterwards
  EXPECT_EQ(store.episode(id)->steps, 20);

  EXPECT_THROW(store.add_steps(id + 7, make_steps(0, 1)), core::InternalError);
  EXPECT_THROW(store.add_frame(id + 7, 0, make_frame(0)), core::InternalError);
  EXPECT_THROW(store.finish(id + 7, "success", "{}"), core::InternalError);

  store.finish(id, "collision", R"({"termination":"collision"})");
  EXPECT_THROW(store.add_steps(id, make_steps(20, 1)), core::InternalError);
  EXPECT_THROW(store.add_frame(id, 20, make_frame(20)), core::InternalError);
  EXPECT_THROW(store.finish(id, "success", "{}"), core::InternalError);
  const std::optional<EpisodeRow> row = store.episode(id);
  EXPECT_EQ(row->termination, "collision");
  EXPECT_EQ(row->steps, 20);
  EXPECT_EQ(row->frames, 0);
}

TEST_F(EpisodeStoreTest, ListsNewestFirstWithFilters) {
  EpisodeStore store(path_);
  struct Flight {
    const char* scene;
    const char* agent;
    const char* mode;
    const char* termination;  // nullptr: still in flight
  };
  const Flight flights[] = {
      {"indoor-01", "skytopia", "point", "success"},  // id 1
      {"urban-07", "skytopia", "image", "collision"}, {"indoor-01", "bc", "point", "timeout"},
      {"indoor-01", "expert", "free", nullptr},       {"urban-07", "bc", "point", "success"},
      {"indoor-01", "skytopia", "image", "success"},  // id 6
  };
  for (const Flight& f : flights) {
    const int64_t id = store.begin(make_info(f.scene, f.agent, f.mode));
    store.add_steps(id, make_steps(0, static_cast<int>(id)));
    if (f.termination) store.finish(id, f.termination, "{}");
  }

  using Ids = std::vector<int64_t>;
  EXPECT_EQ(ids(store.list()), (Ids{6, 5, 4, 3, 2, 1}));
  EXPECT_EQ(ids(store.list({.scene = "indoor-01"})), (Ids{6, 4, 3, 1}));
  EXPECT_EQ(ids(store.list({.agent = "bc"})), (Ids{5, 3}));
  EXPECT_EQ(ids(store.list({.mode = "point"})), (Ids{5, 3, 1}));
  EXPECT_EQ(ids(store.list({.termination = "success"})), (Ids{6, 5, 1}));
  EXPECT_EQ(ids(store.list({.complete_only = true})), (Ids{6, 5, 3, 2, 1}));
  EXPECT_EQ(ids(store.list({.scene = "indoor-01", .agent = "skytopia", .termination = "success"})),
            (Ids{6, 1}));
  EXPECT_EQ(ids(store.list({.scene = "indoor-01", .complete_only = true})), (Ids{6, 3, 1}));
  EXPECT_EQ(ids(store.list({.limit = 2})), (Ids{6, 5}));
  EXPECT_EQ(ids(store.list({.agent = "skytopia", .limit = 1})), (Ids{6}));
  EXPECT_TRUE(store.list({.limit = 0}).empty());
  EXPECT_TRUE(store.list({.scene = "vegetation-99"}).empty());
  EXPECT_THROW(store.list({.limit = -1}), core::InputError);

  // Each row carries its own counts and fields, not its neighbour's.
  for (const EpisodeRow& row : store.list()) {
    const Flight& f = flights[row.id - 1];
    EXPECT_EQ(row.info.scene_id, f.scene);
    EXPECT_EQ(row.info.agent, f.agent);
    EXPECT_EQ(row.info.mode, f.mode);
    EXPECT_EQ(row.state, f.termination ? "complete" : "in_flight");
    EXPECT_EQ(row.termination, f.termination ? f.termination : "");
    EXPECT_EQ(row.steps, row.id);
  }
}

TEST_F(EpisodeStoreTest, RecoversFromAKilledProcess) {
  constexpr int kFinishedSteps = 120, kInFlightSteps = 30;
  const pid_t pid = fork();
  ASSERT_NE(pid, -1);
  if (pid == 0) {
    // The child never returns into gtest: it leaves by SIGKILL with the store still open, as a
    // crashed server would, or by _exit(1) on any failure.
    try {
      EpisodeStore store(path_);
      const int64_t done = store.begin(make_info("indoor-01", "skytopia", "point"));
      const std::vector<StepRow> steps = make_steps(0, kFinishedSteps);
      for (size_t first = 0; first < steps.size(); first += 50) {
        store.add_steps(
            done, std::span(steps).subspan(first, std::min<size_t>(50, steps.size() - first)));
      }
      store.add_frame(done, 0, make_frame(0));
      store.finish(done, "success", R"({"termination":"success"})");
      const int64_t flying = store.begin(make_info("urban-07", "bc", "image"));
      store.add_steps(flying, make_steps(0, kInFlightSteps));
      store.add_frame(flying, 4, make_frame(4));
      kill(getpid(), SIGKILL);
    } catch (...) {
    }
    _exit(1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << "the child failed before the simulated crash, status " << status;
  // No clean close ran: the commits live only in the write-ahead log.
  EXPECT_TRUE(fs::exists(path_ + "-wal"));

  {
    EpisodeStore store(path_);
    EXPECT_EQ(store.recovered_incomplete(), 1);
    const std::vector<EpisodeRow> rows = store.list();
    ASSERT_EQ(ids(rows), (std::vector<int64_t>{2, 1}));
    EXPECT_EQ(rows[1].state, "complete");
    EXPECT_EQ(rows[1].termination, "success");
    EXPECT_EQ(rows[1].steps, kFinishedSteps);
    EXPECT_EQ(rows[1].frames, 1);
    const std::vector<StepRow> stored = store.steps(1);
    const std::vector<StepRow> want = make_steps(0, kFinishedSteps);
    ASSERT_EQ(stored.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) expect_same_step(stored[i], want[i]);

    EXPECT_EQ(rows[0].state, "incomplete");
    EXPECT_TRUE(rows[0].termination.empty());
    EXPECT_EQ(rows[0].steps, kInFlightSteps);
    EXPECT_EQ(store.frame(2, 4), make_frame(4));
    EXPECT_THROW(store.add_steps(2, make_steps(kInFlightSteps, 1)), core::InternalError);
  }
  EpisodeStore again(path_);
  EXPECT_EQ(again.recovered_incomplete(), 0);
  EXPECT_EQ(again.episode(2)->state, "incomplete");
}

TEST_F(EpisodeStoreTest, ReopeningKeepsEverything) {
  {
    EpisodeStore store(path_);
    const int64_t id = store.begin(make_info("indoor-01", "skytopia", "point"));
    store.add_steps(id, make_steps(0, 75));
    store.add_frame(id, 3, make_frame(3));
    store.finish(id, "success", R"({"termination":"success"})");
  }
  EpisodeStore store(path_);
  EXPECT_EQ(store.recovered_incomplete(), 0);
  const std::optional<EpisodeRow> row = store.episode(1);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->state, "complete");
  EXPECT_EQ(row->steps, 75);
  EXPECT_EQ(row->frames, 1);
  EXPECT_EQ(row->result_json, R"({"termination":"success"})");
  EXPECT_EQ(store.frame(1, 3), make_frame(3));
  const std::vector<StepRow> stored = store.steps(1);
  ASSERT_EQ(stored.size(), 75u);
  expect_same_step(stored[74], make_step(74));
  EXPECT_EQ(store.begin(make_info("urban-07", "bc", "image")), 2);  // ids carry on
}

TEST_F(EpisodeStoreTest, RefusesAFileThatIsNotADatabase) {
  std::string garbage;
  for (int i = 0; i < 4096; ++i) garbage.push_back(static_cast<char>((i * 131 + 7) % 251));
  std::ofstream(path_, std::ios::binary) << garbage;

  const std::optional<core::InputError> e = open_error(path_);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->input(), path_);
  EXPECT_NE(std::string(e->what()).find(path_), std::string::npos);
  EXPECT_EQ(std::string(e->what()).find('\n'), std::string::npos);
  // The user's file is left as it was.
  std::ifstream in(path_, std::ios::binary);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), garbage);
}

TEST_F(EpisodeStoreTest, RefusesAnotherProgramsDatabase) {
  raw_exec(path_, "CREATE TABLE bookmarks(url TEXT)");
  const std::optional<core::InputError> e = open_error(path_);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->input(), path_);
}

TEST_F(EpisodeStoreTest, RefusesANewerSchema) {
  { EpisodeStore store(path_); }
  raw_exec(path_, "PRAGMA user_version = 3");
  const std::optional<core::InputError> e = open_error(path_);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->input(), path_);
  EXPECT_NE(e->problem().find("version 3"), std::string::npos) << e->problem();
}

TEST_F(EpisodeStoreTest, MigratesAVersion1File) {
  {
    EpisodeStore store(path_);
    const int64_t id = store.begin(make_info("indoor-01", "expert", "point"));
    store.finish(id, "success", "{}");
  }
  // What version 1 wrote: no comparison column.
  raw_exec(path_,
           "DROP INDEX episodes_comparison; ALTER TABLE episodes DROP COLUMN comparison; "
           "PRAGMA user_version = 1");
  EpisodeStore store(path_);
  const std::vector<EpisodeRow> rows = store.list();
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].termination, "success");
  EXPECT_EQ(rows[0].info.comparison, "");
  EpisodeInfo info = make_info("indoor-01", "expert", "point");
  info.comparison = "c1";
  store.begin(info);
  EXPECT_EQ(store.list({.comparison = "c1"}).size(), 1u);
}

TEST_F(EpisodeStoreTest, GroupsTheRunsOfAComparison) {
  EpisodeStore store(path_);
  const auto run = [&](const char* agent, const char* comparison) {
    EpisodeInfo info = make_info("indoor-01", agent, "point");
    info.comparison = comparison;
    return store.begin(info);
  };
  const int64_t a = run("expert", "c1"), b = run("bc", "c1");
  run("expert", "");
  const int64_t c = run("skytopia", "c2");
  const std::vector<ComparisonRow> groups = store.comparisons();
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].comparison, "c2");
  EXPECT_EQ(groups[0].agents, std::vector<std::string>{"skytopia"});
  EXPECT_EQ(groups[1].comparison, "c1");
  EXPECT_EQ(groups[1].agents, (std::vector<std::string>{"expert", "bc"}));
  EXPECT_EQ(groups[1].scene_id, "indoor-01");
  EXPECT_EQ(ids(store.list({.comparison = "c1"})), (std::vector<int64_t>{b, a}));
  EXPECT_EQ(ids(store.list({.comparison = "c2"})), (std::vector<int64_t>{c}));
  EXPECT_EQ(store.comparisons(1).size(), 1u);
  EXPECT_THROW(store.comparisons(-1), core::InputError);
}

TEST_F(EpisodeStoreTest, RefusesAMissingFolder) {
  const std::string path =
      ::testing::TempDir() + "no_such_folder_" + std::to_string(getpid()) + "/episodes.db";
  const std::optional<core::InputError> e = open_error(path);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->input(), path);
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST_F(EpisodeStoreTest, ReadOnlyOpenChangesNothing) {
  {
    // Closed mid-flight: a read-write open would mark the episode incomplete.
    EpisodeStore store(path_);
    const int64_t id = store.begin(make_info("indoor-01", "expert", "point"));
    store.add_steps(id, make_steps(0, 20));
    store.add_frame(id, 2, make_frame(2));
  }
  const std::string before = file_bytes(path_);
  ASSERT_FALSE(before.empty());
  {
    EpisodeStore store(path_, EpisodeStore::Access::kReadOnly);
    EXPECT_EQ(store.recovered_incomplete(), 0);
    EXPECT_EQ(store.path(), path_);
    ASSERT_TRUE(store.episode(1));
    EXPECT_EQ(store.episode(1)->state, "in_flight");
    EXPECT_EQ(store.steps(1).size(), 20u);
    EXPECT_EQ(store.frame(1, 2), make_frame(2));
    EXPECT_THROW(store.begin(make_info("indoor-01", "bc", "point")), core::InternalError);
    EXPECT_THROW(store.add_steps(1, make_steps(20, 1)), core::InternalError);
    EXPECT_THROW(store.add_frame(1, 4, make_frame(4)), core::InternalError);
    EXPECT_THROW(store.finish(1, "success", "{}"), core::InternalError);
  }
  EXPECT_EQ(file_bytes(path_), before);
  EpisodeStore writer(path_);
  EXPECT_EQ(writer.recovered_incomplete(), 1);
}

TEST_F(EpisodeStoreTest, ReadOnlyOpenRefusesWhatItWouldHaveToChange) {
  const auto read_only = EpisodeStore::Access::kReadOnly;
  std::optional<core::InputError> e = open_error(path_, read_only);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->input(), path_);
  EXPECT_FALSE(fs::exists(path_)) << "a read-only open created the file";

  std::ofstream(path_, std::ios::binary) << "not a database, not at all, but long enough";
  e = open_error(path_, read_only);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->input(), path_);
  remove_files();

  raw_exec(path_, "CREATE TABLE bookmarks(url TEXT)");
  e = open_error(path_, read_only);
  ASSERT_TRUE(e);
  EXPECT_NE(e->problem().find("schema"), std::string::npos) << e->problem();
  remove_files();

  { EpisodeStore store(path_); }
  raw_exec(path_,
           "DROP INDEX episodes_comparison; ALTER TABLE episodes DROP COLUMN comparison; "
           "PRAGMA user_version = 1");
  e = open_error(path_, read_only);
  ASSERT_TRUE(e);
  EXPECT_NE(e->problem().find("migrat"), std::string::npos) << e->problem();
  EXPECT_EQ(std::string(e->what()).find('\n'), std::string::npos);
}

TEST_F(EpisodeStoreTest, ReadsWhileTheRecorderWrites) {
  constexpr int kBatches = 40, kBatch = 50;
  EpisodeStore store(path_);
  const int64_t id = store.begin(make_info("indoor-01", "skytopia", "point"));
  std::atomic<bool> writing = true;
  std::exception_ptr writer_error;
  std::thread writer([&] {
    try {
      for (int b = 0; b < kBatches; ++b) {
        store.add_steps(id, make_steps(b * kBatch, kBatch));
        store.add_frame(id, b * kBatch, make_frame(b));
      }
      store.finish(id, "success", "{}");
    } catch (...) {
      writer_error = std::current_exception();
    }
    writing = false;
  });

  int last_steps = 0;
  bool running = true;
  while (running) {
    running = writing;  // read once more after the writer is done
    const std::vector<EpisodeRow> rows = store.list();
    if (rows.size() != 1u) {  // no ASSERT here: returning would leave the writer unjoined
      ADD_FAILURE() << rows.size() << " episodes listed";
      break;
    }
    // A batch is one transaction under the store's lock: readers see all of it or none.
    EXPECT_EQ(rows[0].steps % kBatch, 0);
    EXPECT_GE(rows[0].steps, last_steps);
    last_steps = rows[0].steps;
    EXPECT_EQ(store.steps(id).size() % kBatch, 0u);
    store.frame_steps(id);
  }
  writer.join();
  if (writer_error) std::rethrow_exception(writer_error);
  EXPECT_EQ(last_steps, kBatches * kBatch);
  EXPECT_EQ(store.episode(id)->state, "complete");
  EXPECT_EQ(store.episode(id)->frames, kBatches);
}

}  // namespace
}  // namespace skytopia::server::station
