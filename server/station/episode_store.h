// Every flight, recorded in SQLite (WAL mode): the episode row, its 50 Hz steps and its frames.
//
//   station::EpisodeStore store(data_dir + "/episodes.db");  // marks crashed flights incomplete
//   int64_t id = store.begin(info);              // a row in state "in_flight"
//   store.add_steps(id, steps);                  // batches, in one transaction each
//   store.add_frame(id, step, jpeg);
//   store.finish(id, "success", result_json);    // state "complete": now it survives any crash
//   std::vector<station::EpisodeRow> rows = store.list({.scene = "indoor-01"});
//
// Durability. Every write is its own committed transaction before the method returns. The WAL runs
// with synchronous=NORMAL: a commit reaches the operating system at once, so it survives the
// process being killed at any point, but the last steps and frames may be lost on power loss or a
// kernel crash. finish() also syncs the WAL to disk (synchronous=FULL for that one commit), so a
// completed episode, with every step and frame written before it, survives power loss as well.
// Opening the store marks every episode still "in_flight" (the process died, or closed the store,
// during it) as "incomplete", so one process at a time should record into a database file.
//
// Read-only. EpisodeStore(path, Access::kReadOnly) never writes to the file: it does not create a
// missing one, mark anything incomplete or migrate an older schema (it refuses one, naming the
// path), and its writers throw core::InternalError. Readers such as `skytopia export` open a
// database that a running station may be recording into this way.
//
// Threads. Every method is thread-safe: one connection, guarded by a mutex, serves the recorder
// thread's writes and the HTTP threads' reads. Each call holds the lock for its whole transaction,
// so a reader sees a batch of steps entirely or not at all.
//
// Errors. Opening throws core::InputError naming the path when the file cannot be opened, is not
// a SQLite database, is some other program's database, or has a newer schema than this build.
// SQLite failures afterwards (disk full, I/O errors) throw core::InternalError with SQLite's
// message: they are not the user's input.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace skytopia::server::station {

/// What is known of a flight when it starts.
struct EpisodeInfo {
  std::string episode_json;  ///< the eval::Episode as in an episode file (one episode object)
  std::string episode_id;
  std::string scene_id;
  std::string agent;
  std::string mode;  ///< "point", "image" or "free"
  uint64_t seed = 0;
  std::string comparison;  ///< the comparison this run belongs to ("c3"), or empty
};

/// One 50 Hz control step, as stored.
struct StepRow {
  int step = 0;
  double time = 0.0;
  float position[3] = {0, 0, 0};
  float orientation[4] = {1, 0, 0, 0};  ///< w, x, y, z
  float velocity[3] = {0, 0, 0};        ///< world
  float command[3] = {0, 0, 0};         ///< vx, vy, yaw_rate
  float clearance = 0.f;
  float goal_distance = 0.f;
};

struct EpisodeRow {
  int64_t id = 0;
  EpisodeInfo info;
  std::string state;        ///< "in_flight", "complete" or "incomplete"
  std::string termination;  ///< eval::termination_name, empty until complete
  std::string result_json;  ///< eval::format_episode_result, empty until complete
  int steps = 0;            ///< step rows stored
  int frames = 0;           ///< frame rows stored
  std::string started_at;   ///< UTC, ISO 8601
  std::string finished_at;  ///< UTC, ISO 8601, empty until complete
};

/// The runs of one comparison, as listed.
struct ComparisonRow {
  std::string comparison, scene_id, mode;
  std::vector<std::string> agents;  ///< in the order they started
  std::string started_at;           ///< of the first run
};

struct EpisodeFilter {
  /// Empty: any (the {} keep -Wextra quiet).
  std::string scene{}, agent{}, mode{}, termination{}, comparison{};
  bool complete_only = false;
  int limit = 1000;  ///< at most this many rows; negative is an InputError naming "limit"
};

class EpisodeStore {
 public:
  enum class Access { kReadWrite, kReadOnly };
  /// Opens or creates the database at `path` (its folder must exist); kReadOnly only opens it.
  explicit EpisodeStore(const std::string& path, Access access = Access::kReadWrite);
  ~EpisodeStore();
  EpisodeStore(const EpisodeStore&) = delete;
  EpisodeStore& operator=(const EpisodeStore&) = delete;

  /// Episodes that an earlier process left "in_flight", marked "incomplete" by this open.
  int recovered_incomplete() const { return recovered_; }
  /// The database file, as given.
  const std::string& path() const;

  /// Inserts the episode in state "in_flight", started now; returns its id.
  int64_t begin(const EpisodeInfo& info);
  /// The writers below throw core::InternalError (a recorder bug) unless the episode is one of
  /// this database's and still in flight, or when a step is stored twice.
  void add_steps(int64_t episode, std::span<const StepRow> steps);
  void add_frame(int64_t episode, int step, std::span<const uint8_t> jpeg);
  /// Marks the episode complete with its termination (eval::termination_name) and result
  /// (eval::format_episode_result), and commits durably (see Durability above).
  void finish(int64_t episode, const std::string& termination, const std::string& result_json);

  std::optional<EpisodeRow> episode(int64_t id) const;
  /// Matching episodes, newest (highest id) first.
  std::vector<EpisodeRow> list(const EpisodeFilter& filter = {}) const;
  /// Comparisons, newest first, at most `limit` (negative is an InputError naming "limit").
  std::vector<ComparisonRow> comparisons(int limit = 100) const;
  /// The episode's steps by ascending step; empty for an unknown episode.
  std::vector<StepRow> steps(int64_t episode) const;
  /// The JPEG stored for `step`, or nullopt.
  std::optional<std::vector<uint8_t>> frame(int64_t episode, int step) const;
  /// Steps that have a frame, ascending.
  std::vector<int> frame_steps(int64_t episode) const;

 private:
  struct Db;
  std::unique_ptr<Db> db_;
  int recovered_ = 0;
};

}  // namespace skytopia::server::station
