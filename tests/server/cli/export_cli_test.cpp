// `skytopia export` as a user runs it: a database made here, an MCAP file out that the spec checker
// reads back, the database untouched, and bad input reported in one line with exit code 2.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "server/station/episode_store.h"
#include "tests/server/cli/cli_test_util.h"
#include "tests/server/mcap/mcap_check.h"
#include "tests/server/mcap/sample_recording.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using skytopia::server::station::EpisodeStore;
using skytopia::testing::Result;
using skytopia::testing::slurp;

class ExportCli : public skytopia::testing::CliTest {
 protected:
  // Episode 1 on its own, 2 and 3 the runs of comparison c1, and 4 still in flight.
  void SetUp() override {
    CliTest::SetUp();
    db_ = dir_ / "episodes.db";
    EpisodeStore store(db_.string());
    namespace t = skytopia::testing;
    t::record_sample_run(&store, {.steps = 60, .frame_every = 2});
    t::record_sample_run(&store, {.agent = "expert", .comparison = "c1", .steps = 40});
    t::record_sample_run(&store, {.agent = "skytopia", .comparison = "c1", .steps = 25});
    t::record_sample_run(&store, {.steps = 10, .finish = false});
  }
  std::string db_args() const { return " --db '" + db_.string() + "'"; }
  std::string out_args(const fs::path& out) const { return " --out '" + out.string() + "'"; }

  // Runs the export with --json; checks exit 0 and the file against the spec and the summary.
  json export_valid(const std::string& what, const fs::path& out) {
    const Result r = run("export " + what + db_args() + out_args(out) + " --json");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    const json summary = json::parse(r.out, nullptr, false);
    if (summary.is_discarded()) {
      ADD_FAILURE() << "not JSON: " << r.out;
      return {};
    }
    const std::string bytes = slurp(out);
    std::vector<std::string> problems;
    const skytopia::testing::McapContents c = skytopia::testing::read_mcap(bytes, &problems);
    for (const std::string& p : problems) ADD_FAILURE() << p;
    EXPECT_EQ(summary["bytes"], bytes.size());
    EXPECT_EQ(summary["messages"], c.messages.size());
    std::map<std::string, size_t> counts;
    for (const auto& m : c.messages) ++counts[c.channels.at(m.channel).topic];
    for (const json& ch : summary["channels"])
      EXPECT_EQ(ch["messages"], counts[ch["topic"].get<std::string>()]) << ch["topic"];
    return summary;
  }
  fs::path db_;
};

size_t messages_on(const json& summary, const std::string& topic) {
  for (const json& ch : summary["channels"])
    if (ch["topic"] == topic) return ch["messages"];
  ADD_FAILURE() << "no channel " << topic;
  return 0;
}

TEST_F(ExportCli, ExportsAnEpisodeAndLeavesTheDatabaseAsItWas) {
  const std::string before = slurp(db_);
  const json s = export_valid("1", dir_ / "one.mcap");
  EXPECT_EQ(s["channels"].size(), 6u);
  EXPECT_EQ(messages_on(s, "/pose"), 60u);
  EXPECT_EQ(messages_on(s, "/camera"), 30u);
  EXPECT_EQ(messages_on(s, "/tf"), 61u);
  EXPECT_EQ(s["first_log_time"], 0);
  EXPECT_GT(s["last_log_time"].get<uint64_t>(), 1'170'000'000u);
  EXPECT_LT(s["last_log_time"].get<uint64_t>(), 1'190'000'000u);

  // The episode in flight is still in flight: a read-write open would have marked it incomplete.
  export_valid("4", dir_ / "four.mcap");
  EXPECT_EQ(slurp(db_), before);
  EXPECT_EQ(EpisodeStore(db_.string(), EpisodeStore::Access::kReadOnly).episode(4)->state,
            "in_flight");
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(ExportCli, ExportsEveryRunOfAComparison) {
  const json s = export_valid("--comparison c1", dir_ / "c1.mcap");
  EXPECT_EQ(s["channels"].size(), 12u);
  EXPECT_EQ(messages_on(s, "/expert/pose"), 40u);
  EXPECT_EQ(messages_on(s, "/skytopia/pose"), 25u);
  EXPECT_EQ(messages_on(s, "/skytopia/camera"), 13u);
}

TEST_F(ExportCli, SaysWhatItWrote) {
  const fs::path out = dir_ / "one.mcap";
  const Result r = run("export 1" + db_args() + out_args(out));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote " + out.string() + ": 6 channels, "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("/camera"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" s\n"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out));
}

TEST_F(ExportCli, BadInputIsOneLineAndExit2) {
  const fs::path out = dir_ / "out.mcap";
  const std::string before = slurp(db_);
  expect_bad_input("export 99" + db_args() + out_args(out), "episode 99");
  expect_bad_input("export abc" + db_args() + out_args(out), "EPISODE_ID");
  expect_bad_input("export" + db_args() + out_args(out), "EPISODE_ID");
  expect_bad_input("export 1 --comparison c1" + db_args() + out_args(out), "EPISODE_ID");
  expect_bad_input("export --comparison c9" + db_args() + out_args(out), "comparison c9");
  expect_bad_input("export 1" + out_args(out), "--db");

  // Databases that are not ours: missing, not SQLite, another program's.
  const fs::path missing = dir_ / "missing.db";
  expect_bad_input("export 1 --db '" + missing.string() + "'" + out_args(out), missing.string());
  EXPECT_FALSE(fs::exists(missing));
  const fs::path text = write("notes.db", "a shopping list, not a database at all");
  expect_bad_input("export 1 --db '" + text.string() + "'" + out_args(out), text.string());
  const fs::path other = dir_ / "bookmarks.db";
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(other.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "CREATE TABLE bookmarks(url TEXT)", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  expect_bad_input("export 1 --db '" + other.string() + "'" + out_args(out), other.string());

  // Outputs that cannot be written: a missing folder, a folder, the database itself.
  const fs::path nowhere = dir_ / "no_such_folder" / "out.mcap";
  expect_bad_input("export 1" + db_args() + out_args(nowhere), nowhere.string());
  fs::create_directories(dir_ / "a_folder");
  expect_bad_input("export 1" + db_args() + out_args(dir_ / "a_folder"),
                   (dir_ / "a_folder").string());
  expect_bad_input("export 1" + db_args() + out_args(db_), db_.string());

  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(slurp(db_), before);
}

}  // namespace
