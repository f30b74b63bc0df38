#include "server/station/episode_store.h"

#include <sqlite3.h>

#include <algorithm>
#include <array>
#include <limits>
#include <mutex>
#include <string_view>

#include "engine/core/error.h"

namespace skytopia::server::station {
namespace {

// Bump on every schema change, and migrate older files when opening them.
constexpr int kSchemaVersion = 2;
// Another process (the CLI listing episodes, a second recorder) may hold the write lock briefly.
constexpr int kBusyTimeoutMs = 5000;

// A new file gets version 1's schema and then every migration, so that an old file and a new
// one end up alike.
constexpr const char* kCreateSchema = R"sql(
CREATE TABLE episodes(
  id INTEGER PRIMARY KEY,
  episode_id TEXT NOT NULL,
  scene_id TEXT NOT NULL,
  agent TEXT NOT NULL,
  mode TEXT NOT NULL,
  seed INTEGER NOT NULL,
  episode_json TEXT NOT NULL,
  state TEXT NOT NULL CHECK(state IN ('in_flight', 'complete', 'incomplete')),
  termination TEXT,
  result_json TEXT,
  started_at TEXT NOT NULL,
  finished_at TEXT,
  -- Row counts of steps and frames, kept in the writers' transactions: counting 3000 steps per
  -- episode on every list() took 68 ms for 100 episodes, under the lock the recorder waits on.
  n_steps INTEGER NOT NULL DEFAULT 0,
  n_frames INTEGER NOT NULL DEFAULT 0);
CREATE INDEX episodes_scene_id ON episodes(scene_id);
CREATE INDEX episodes_agent ON episodes(agent);
-- Float columns are nullable because SQLite stores a NaN as NULL; reading maps NULL back to NaN.
CREATE TABLE steps(
  episode INTEGER NOT NULL,
  step INTEGER NOT NULL,
  time REAL,
  px REAL, py REAL, pz REAL,
  qw REAL, qx REAL, qy REAL, qz REAL,
  vx REAL, vy REAL, vz REAL,
  cvx REAL, cvy REAL, cyaw REAL,
  clearance REAL,
  goal_distance REAL,
  PRIMARY KEY(episode, step)) WITHOUT ROWID;
CREATE TABLE frames(
  episode INTEGER NOT NULL,
  step INTEGER NOT NULL,
  jpeg BLOB NOT NULL,
  PRIMARY KEY(episode, step));
)sql";

// Version 2 groups the runs of a comparison (several agents flown on one episode).
constexpr const char* kMigrateTo2 = R"sql(
ALTER TABLE episodes ADD COLUMN comparison TEXT NOT NULL DEFAULT '';
CREATE INDEX episodes_comparison ON episodes(comparison);
)sql";

constexpr const char* kEpisodeColumns = R"sql(
SELECT id, episode_id, scene_id, agent, mode, seed, episode_json, state, termination, result_json,
       started_at, finished_at, n_steps, n_frames, comparison
FROM episodes)sql";

// list() filters, one bit each; a statement is prepared per combination so that SQLite can use
// the scene and agent indices instead of scanning every episode.
constexpr unsigned kByScene = 1, kByAgent = 2, kByMode = 4, kByTermination = 8, kCompleteOnly = 16,
                   kByComparison = 32;
constexpr size_t kListFilterCombinations = 64;

struct StmtDeleter {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using StmtPtr = std::unique_ptr<sqlite3_stmt, StmtDeleter>;

// The statement's head ("INSERT INTO steps"), enough to say what failed in one line.
std::string_view brief(std::string_view sql) {
  sql = sql.substr(0, std::min(sql.find('('), size_t{60}));
  while (!sql.empty() && (sql.front() == '\n' || sql.front() == ' ')) sql.remove_prefix(1);
  while (!sql.empty() && (sql.back() == '\n' || sql.back() == ' ')) sql.remove_suffix(1);
  return sql;
}

// The connection and the failure policy, apart from EpisodeStore::Db so that the helpers below
// can name it (Db is private to EpisodeStore).
struct Connection {
  std::string path;
  sqlite3* conn = nullptr;
  // While true, SQLite failures are the file's fault (InputError); afterwards they are ours.
  bool opening = true;

  Connection() = default;
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  // Runs after the derived Db has finalized its statements; close_v2 would wait for any left.
  ~Connection() { sqlite3_close_v2(conn); }

  [[noreturn]] void fail(std::string_view what) const {
    std::string message = std::string(what) + ": " + sqlite3_errmsg(conn);
    if (opening) throw core::InputError(path, message);
    throw core::InternalError("episode store " + path + ": " + message);
  }

  void exec(const char* sql, std::string_view what = {}) const {
    if (sqlite3_exec(conn, sql, nullptr, nullptr, nullptr) != SQLITE_OK) {
      fail(what.empty() ? brief(sql) : what);
    }
  }

  StmtPtr prepare(const std::string& sql) const {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v3(conn, sql.c_str(), -1, SQLITE_PREPARE_PERSISTENT, &s, nullptr) !=
        SQLITE_OK) {
      fail("preparing " + std::string(brief(sql)));
    }
    return StmtPtr(s);
  }

  int64_t query_int(const char* sql) const {
    StmtPtr s = prepare(sql);
    if (sqlite3_step(s.get()) != SQLITE_ROW) fail(brief(sql));
    return sqlite3_column_int64(s.get(), 0);
  }
};

// One execution of a cached statement: binds, steps, and resets it on scope exit so that the
// next call finds it clean even after an exception.
class Run {
 public:
  Run(const Connection& db, const StmtPtr& stmt) : db_(db), s_(stmt.get()) {}
  ~Run() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  Run(const Run&) = delete;
  Run& operator=(const Run&) = delete;

  void bind_int(int i, int64_t v) { check(sqlite3_bind_int64(s_, i, v)); }
  void bind_real(int i, double v) { check(sqlite3_bind_double(s_, i, v)); }
  void bind_text(int i, std::string_view v) {
    // A null pointer would bind NULL; the columns want the empty string.
    const char* data = v.data() ? v.data() : "";
    check(sqlite3_bind_text64(s_, i, data, v.size(), SQLITE_TRANSIENT, SQLITE_UTF8));
  }
  void bind_blob(int i, std::span<const uint8_t> v) {
    // A null pointer would bind NULL, which the NOT NULL column refuses; an empty blob is valid.
    check(v.empty() ? sqlite3_bind_zeroblob(s_, i, 0)
                    : sqlite3_bind_blob64(s_, i, v.data(), v.size(), SQLITE_STATIC));
  }

  /// Steps once: true with a row to read, false when done.
  bool row() {
    int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) db_.fail(brief(sqlite3_sql(s_)));
    return false;
  }
  void done() {
    if (row()) db_.fail(std::string("unexpected row from ") + std::string(brief(sqlite3_sql(s_))));
  }

  int64_t int_at(int c) const { return sqlite3_column_int64(s_, c); }
  double real_at(int c) const {
    return sqlite3_column_type(s_, c) == SQLITE_NULL ? std::numeric_limits<double>::quiet_NaN()
                                                     : sqlite3_column_double(s_, c);
  }
  float float_at(int c) const { return static_cast<float>(real_at(c)); }
  std::string text_at(int c) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(s_, c));
    return p ? std::string(p, static_cast<size_t>(sqlite3_column_bytes(s_, c))) : std::string();
  }
  std::vector<uint8_t> blob_at(int c) const {
    const auto* p = static_cast<const uint8_t*>(sqlite3_column_blob(s_, c));
    return p ? std::vector<uint8_t>(p, p + sqlite3_column_bytes(s_, c)) : std::vector<uint8_t>();
  }

 private:
  void check(int rc) const {
    if (rc != SQLITE_OK) db_.fail("binding " + std::string(brief(sqlite3_sql(s_))));
  }

  const Connection& db_;
  sqlite3_stmt* s_;
};

// BEGIN IMMEDIATE takes the write lock at once, so a second process waits in busy_timeout instead
// of failing halfway through a transaction that started as a reader.
class Transaction {
 public:
  explicit Transaction(const Connection& db) : db_(db) { db_.exec("BEGIN IMMEDIATE"); }
  ~Transaction() {
    // SQLite has already rolled back after some errors (a full disk); then there is nothing left.
    if (!committed_ && !sqlite3_get_autocommit(db_.conn)) {
      sqlite3_exec(db_.conn, "ROLLBACK", nullptr, nullptr, nullptr);
    }
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

  void commit() {
    db_.exec("COMMIT");
    committed_ = true;
  }

 private:
  const Connection& db_;
  bool committed_ = false;
};

// Columns 0..14 of kEpisodeColumns.
EpisodeRow read_episode(const Run& r) {
  EpisodeRow row;
  row.id = r.int_at(0);
  row.info.episode_id = r.text_at(1);
  row.info.scene_id = r.text_at(2);
  row.info.agent = r.text_at(3);
  row.info.mode = r.text_at(4);
  row.info.seed = static_cast<uint64_t>(r.int_at(5));  // stored as its int64 bit pattern
  row.info.episode_json = r.text_at(6);
  row.state = r.text_at(7);
  row.termination = r.text_at(8);
  row.result_json = r.text_at(9);
  row.started_at = r.text_at(10);
  row.finished_at = r.text_at(11);
  row.steps = static_cast<int>(r.int_at(12));
  row.frames = static_cast<int>(r.int_at(13));
  row.info.comparison = r.text_at(14);
  return row;
}

std::string list_sql(unsigned mask) {
  std::string sql = kEpisodeColumns;
  std::string where;
  auto add = [&](unsigned bit, const char* condition) {
    if (!(mask & bit)) return;
    where += where.empty() ? " WHERE " : " AND ";
    where += condition;
  };
  add(kByScene, "scene_id = ?1");
  add(kByAgent, "agent = ?2");
  add(kByMode, "mode = ?3");
  add(kByTermination, "termination = ?4");
  add(kCompleteOnly, "state = 'complete'");
  add(kByComparison, "comparison = ?6");
  return sql + where + " ORDER BY id DESC LIMIT ?5";
}

}  // namespace

struct EpisodeStore::Db : Connection {
  std::mutex mutex;
  bool read_only = false;
  StmtPtr insert_episode, insert_step, insert_frame, finish_episode, state_of, count_rows;
  StmtPtr select_episode, select_steps, select_frame, select_frame_steps, select_comparisons;
  std::array<StmtPtr, kListFilterCombinations> list;  // prepared on first use

  void demand_writable() const {
    if (read_only) throw core::InternalError("episode store " + path + ": opened read-only");
  }
  void demand_in_flight(int64_t episode) const;
  void add_counts(int64_t episode, int64_t steps, int64_t frames) const {
    Run r(*this, count_rows);
    r.bind_int(1, episode);
    r.bind_int(2, steps);
    r.bind_int(3, frames);
    r.done();
  }
};

void EpisodeStore::Db::demand_in_flight(int64_t episode) const {
  Run r(*this, state_of);
  r.bind_int(1, episode);
  if (!r.row()) {
    throw core::InternalError("episode store " + path + ": no episode " + std::to_string(episode));
  }
  if (std::string state = r.text_at(0); state != "in_flight") {
    throw core::InternalError("episode store " + path + ": episode " + std::to_string(episode) +
                              " is " + state + ", not in flight");
  }
}

namespace {

// The schema version of an open file, refused when it is newer than this build's.
int64_t schema_version(const Connection& db) {
  const int64_t version = db.query_int("PRAGMA user_version");
  if (version > kSchemaVersion) {
    throw core::InputError(db.path, "schema version " + std::to_string(version) +
                                        " is newer than this build reads (" +
                                        std::to_string(kSchemaVersion) + ")");
  }
  return version;
}

// Creates or migrates the schema, and marks what an earlier process left in flight incomplete;
// returns how many it marked.
int open_for_writing(const Connection& db) {
  // The first statements read the header: a file that is not SQLite fails here.
  db.exec("PRAGMA journal_mode=WAL", "cannot read it as SQLite");
  db.exec("PRAGMA synchronous=NORMAL");
  Transaction t(db);
  int64_t version = schema_version(db);
  if (version == 0) {
    if (db.query_int("SELECT count(*) FROM sqlite_master") != 0) {
      throw core::InputError(db.path, "a SQLite database without the episode store's schema");
    }
    db.exec(kCreateSchema);
    version = 1;
  }
  if (version < 2) db.exec(kMigrateTo2);
  db.exec(("PRAGMA user_version=" + std::to_string(kSchemaVersion)).c_str());
  // Only a process that died (or closed the store) mid-flight leaves an episode in flight.
  db.exec("UPDATE episodes SET state = 'incomplete' WHERE state = 'in_flight'");
  const int recovered = sqlite3_changes(db.conn);
  t.commit();
  return recovered;
}

// Checks that the file holds this build's schema, writing nothing.
void open_for_reading(const Connection& db) {
  db.exec("SELECT count(*) FROM sqlite_master", "cannot read it as SQLite");
  const int64_t version = schema_version(db);
  if (version == 0)
    throw core::InputError(db.path, "a SQLite database without the episode store's schema");
  if (version < kSchemaVersion) {
    throw core::InputError(db.path, "schema version " + std::to_string(version) +
                                        " needs migrating, which a read-only open does not do "
                                        "(`skytopia serve --db` migrates it)");
  }
}

}  // namespace

EpisodeStore::EpisodeStore(const std::string& path, Access access) : db_(std::make_unique<Db>()) {
  Db& db = *db_;
  db.path = path;
  db.read_only = access == Access::kReadOnly;
  const int mode = db.read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  if (sqlite3_open_v2(path.c_str(), &db.conn, mode | SQLITE_OPEN_FULLMUTEX, nullptr) != SQLITE_OK) {
    // A failed open still allocates the handle that carries the message; ~Connection closes it.
    if (!db.conn) throw core::InputError(path, "cannot open: out of memory");
    db.fail("cannot open");
  }
  sqlite3_extended_result_codes(db.conn, 1);
  sqlite3_busy_timeout(db.conn, kBusyTimeoutMs);
  if (db.read_only) {
    open_for_reading(db);
  } else {
    recovered_ = open_for_writing(db);
  }

  db.insert_episode = db.prepare(
      "INSERT INTO episodes(episode_id, scene_id, agent, mode, seed, episode_json, comparison, "
      "state, started_at) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, 'in_flight', "
      "strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))");
  db.select_comparisons = db.prepare(
      "SELECT comparison, scene_id, mode, group_concat(agent, ','), min(started_at) FROM "
      "(SELECT * FROM episodes WHERE comparison != '' ORDER BY id) GROUP BY comparison "
      "ORDER BY max(id) DESC LIMIT ?1");
  db.insert_step = db.prepare(
      "INSERT INTO steps(episode, step, time, px, py, pz, qw, qx, qy, qz, vx, vy, vz, cvx, cvy, "
      "cyaw, clearance, goal_distance) "
      "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18)");
  db.insert_frame = db.prepare("INSERT INTO frames(episode, step, jpeg) VALUES(?1, ?2, ?3)");
  db.count_rows = db.prepare(
      "UPDATE episodes SET n_steps = n_steps + ?2, n_frames = n_frames + ?3 WHERE id = ?1");
  db.finish_episode = db.prepare(
      "UPDATE episodes SET state = 'complete', termination = ?2, result_json = ?3, "
      "finished_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = ?1");
  db.state_of = db.prepare("SELECT state FROM episodes WHERE id = ?1");
  db.select_episode = db.prepare(std::string(kEpisodeColumns) + " WHERE id = ?1");
  db.select_steps = db.prepare(
      "SELECT step, time, px, py, pz, qw, qx, qy, qz, vx, vy, vz, cvx, cvy, cyaw, clearance, "
      "goal_distance FROM steps WHERE episode = ?1 ORDER BY step");
  db.select_frame = db.prepare("SELECT jpeg FROM frames WHERE episode = ?1 AND step = ?2");
  db.select_frame_steps = db.prepare("SELECT step FROM frames WHERE episode = ?1 ORDER BY step");
  db.opening = false;
}

EpisodeStore::~EpisodeStore() = default;

const std::string& EpisodeStore::path() const { return db_->path; }

int64_t EpisodeStore::begin(const EpisodeInfo& info) {
  db_->demand_writable();
  std::lock_guard lock(db_->mutex);
  Run r(*db_, db_->insert_episode);
  r.bind_text(1, info.episode_id);
  r.bind_text(2, info.scene_id);
  r.bind_text(3, info.agent);
  r.bind_text(4, info.mode);
  r.bind_int(5, static_cast<int64_t>(info.seed));
  r.bind_text(6, info.episode_json);
  r.bind_text(7, info.comparison);
  r.done();
  return sqlite3_last_insert_rowid(db_->conn);
}

void EpisodeStore::add_steps(int64_t episode, std::span<const StepRow> steps) {
  db_->demand_writable();
  if (steps.empty()) return;
  std::lock_guard lock(db_->mutex);
  Transaction t(*db_);
  db_->demand_in_flight(episode);
  for (const StepRow& s : steps) {
    Run r(*db_, db_->insert_step);
    r.bind_int(1, episode);
    r.bind_int(2, s.step);
    r.bind_real(3, s.time);
    int i = 4;
    for (float v : s.position) r.bind_real(i++, v);
    for (float v : s.orientation) r.bind_real(i++, v);
    for (float v : s.velocity) r.bind_real(i++, v);
    for (float v : s.command) r.bind_real(i++, v);
    r.bind_real(i++, s.clearance);
    r.bind_real(i++, s.goal_distance);
    r.done();
  }
  db_->add_counts(episode, static_cast<int64_t>(steps.size()), 0);
  t.commit();
}

void EpisodeStore::add_frame(int64_t episode, int step, std::span<const uint8_t> jpeg) {
  db_->demand_writable();
  std::lock_guard lock(db_->mutex);
  Transaction t(*db_);
  db_->demand_in_flight(episode);
  {
    Run r(*db_, db_->insert_frame);
    r.bind_int(1, episode);
    r.bind_int(2, step);
    r.bind_blob(3, jpeg);
    r.done();
  }
  db_->add_counts(episode, 0, 1);
  t.commit();
}

void EpisodeStore::finish(int64_t episode, const std::string& termination,
                          const std::string& result_json) {
  db_->demand_writable();
  std::lock_guard lock(db_->mutex);
  // FULL syncs the WAL at this commit, which makes every earlier step and frame durable too; the
  // cost is one fsync per episode.
  db_->exec("PRAGMA synchronous=FULL");
  struct RestoreNormal {
    const Db& db;
    ~RestoreNormal() {
      sqlite3_exec(db.conn, "PRAGMA synchronous=NORMAL", nullptr, nullptr, nullptr);
    }
  } restore{*db_};
  Transaction t(*db_);
  db_->demand_in_flight(episode);
  {
    Run r(*db_, db_->finish_episode);
    r.bind_int(1, episode);
    r.bind_text(2, termination);
    r.bind_text(3, result_json);
    r.done();
  }
  t.commit();
}

std::optional<EpisodeRow> EpisodeStore::episode(int64_t id) const {
  std::lock_guard lock(db_->mutex);
  Run r(*db_, db_->select_episode);
  r.bind_int(1, id);
  if (!r.row()) return std::nullopt;
  return read_episode(r);
}

std::vector<EpisodeRow> EpisodeStore::list(const EpisodeFilter& filter) const {
  if (filter.limit < 0) {
    throw core::InputError("limit", "must be 0 or more, got " + std::to_string(filter.limit));
  }
  unsigned mask = (filter.scene.empty() ? 0u : kByScene) | (filter.agent.empty() ? 0u : kByAgent) |
                  (filter.mode.empty() ? 0u : kByMode) |
                  (filter.termination.empty() ? 0u : kByTermination) |
                  (filter.complete_only ? kCompleteOnly : 0u) |
                  (filter.comparison.empty() ? 0u : kByComparison);
  std::lock_guard lock(db_->mutex);
  StmtPtr& stmt = db_->list[mask];
  if (!stmt) stmt = db_->prepare(list_sql(mask));
  Run r(*db_, stmt);
  if (mask & kByScene) r.bind_text(1, filter.scene);
  if (mask & kByAgent) r.bind_text(2, filter.agent);
  if (mask & kByMode) r.bind_text(3, filter.mode);
  if (mask & kByTermination) r.bind_text(4, filter.termination);
  r.bind_int(5, filter.limit);
  if (mask & kByComparison) r.bind_text(6, filter.comparison);
  std::vector<EpisodeRow> rows;
  while (r.row()) rows.push_back(read_episode(r));
  return rows;
}

std::vector<ComparisonRow> EpisodeStore::comparisons(int limit) const {
  if (limit < 0) throw core::InputError("limit", "must be 0 or more, got " + std::to_string(limit));
  std::lock_guard lock(db_->mutex);
  Run r(*db_, db_->select_comparisons);
  r.bind_int(1, limit);
  std::vector<ComparisonRow> out;
  while (r.row()) {
    ComparisonRow& c = out.emplace_back();
    c.comparison = r.text_at(0);
    c.scene_id = r.text_at(1);
    c.mode = r.text_at(2);
    std::string agents = r.text_at(3);
    for (size_t start = 0; start <= agents.size();) {
      const size_t comma = std::min(agents.find(',', start), agents.size());
      c.agents.push_back(agents.substr(start, comma - start));
      start = comma + 1;
    }
    c.started_at = r.text_at(4);
  }
  return out;
}

std::vector<StepRow> EpisodeStore::steps(int64_t episode) const {
  std::lock_guard lock(db_->mutex);
  Run r(*db_, db_->select_steps);
  r.bind_int(1, episode);
  std::vector<StepRow> out;
  while (r.row()) {
    StepRow& s = out.emplace_back();
    s.step = static_cast<int>(r.int_at(0));
    s.time = r.real_at(1);
    int c = 2;
    for (float& v : s.position) v = r.float_at(c++);
    for (float& v : s.orientation) v = r.float_at(c++);
    for (float& v : s.velocity) v = r.float_at(c++);
    for (float& v : s.command) v = r.float_at(c++);
    s.clearance = r.float_at(c++);
    s.goal_distance = r.float_at(c++);
  }
  return out;
}

std::optional<std::vector<uint8_t>> EpisodeStore::frame(int64_t episode, int step) const {
  std::lock_guard lock(db_->mutex);
  Run r(*db_, db_->select_frame);
  r.bind_int(1, episode);
  r.bind_int(2, step);
  if (!r.row()) return std::nullopt;
  return r.blob_at(0);
}

std::vector<int> EpisodeStore::frame_steps(int64_t episode) const {
  std::lock_guard lock(db_->mutex);
  Run r(*db_, db_->select_frame_steps);
  r.bind_int(1, episode);
  std::vector<int> out;
  while (r.row()) out.push_back(static_cast<int>(r.int_at(0)));
  return out;
}

}  // namespace skytopia::server::station
