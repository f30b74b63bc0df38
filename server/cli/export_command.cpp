#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/error.h"
#include "server/cli/commands.h"
#include "server/mcap/episode_mcap.h"
#include "server/mcap/mcap_writer.h"
#include "server/station/episode_store.h"

namespace skytopia::server::cli {

namespace {

namespace fs = std::filesystem;

struct ExportArgs {
  std::string episode;
  std::string comparison;
  std::string db;
  std::string out;
  bool json = false;
};

int64_t parse_episode_id(const std::string& text) {
  size_t used = 0;
  long long id = 0;
  try {
    id = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || id < 1)
    throw core::InputError("EPISODE_ID", "'" + text +
                                             "' is not an episode id (a number, as in "
                                             "the Replay list)");
  return id;
}

// Renaming the export over the database would lose it.
void refuse_the_database_as_output(const ExportArgs& a) {
  std::error_code ec;
  if (fs::equivalent(a.out, a.db, ec))
    throw core::InputError(a.out, "is the episode database itself; give --out another file");
}

nlohmann::json summary_json(const ExportArgs& a, const mcap::Summary& s, double seconds) {
  nlohmann::json channels = nlohmann::json::array();
  for (const mcap::ChannelSummary& c : s.channels)
    channels.push_back({{"topic", c.topic},
                        {"schema", c.schema},
                        {"messages", c.messages},
                        {"first_log_time", c.first_log_time},
                        {"last_log_time", c.last_log_time}});
  return {{"file", a.out},
          {"bytes", s.bytes},
          {"messages", s.messages},
          {"chunks", s.chunks},
          {"seconds", seconds},
          {"first_log_time", s.first_log_time},
          {"last_log_time", s.last_log_time},
          {"channels", channels}};
}

void print_summary(const ExportArgs& a, const mcap::Summary& s, double seconds) {
  std::printf("wrote %s: %zu channels, %llu messages, %.1f MB in %.2f s\n", a.out.c_str(),
              s.channels.size(), static_cast<unsigned long long>(s.messages), s.bytes / 1e6,
              seconds);
  for (const mcap::ChannelSummary& c : s.channels)
    std::printf("  %-28s %-26s %6llu messages, %.3f to %.3f s\n", c.topic.c_str(), c.schema.c_str(),
                static_cast<unsigned long long>(c.messages), c.first_log_time / 1e9,
                c.last_log_time / 1e9);
}

void run_export(const ExportArgs& a) {
  if (a.episode.empty() == a.comparison.empty())
    throw core::InputError("EPISODE_ID", "give either an episode id or --comparison CID");
  const int64_t id = a.episode.empty() ? 0 : parse_episode_id(a.episode);
  refuse_the_database_as_output(a);
  const auto t0 = std::chrono::steady_clock::now();
  // Read-only: exporting never changes the database, even one a station is recording into.
  const station::EpisodeStore store(a.db, station::EpisodeStore::Access::kReadOnly);
  const mcap::Recording recording = a.comparison.empty()
                                        ? mcap::episode_recording(store, id)
                                        : mcap::comparison_recording(store, a.comparison);
  const mcap::Summary s = mcap::write_mcap_file(
      a.out, [&](mcap::McapWriter& w) { mcap::write_recording(store, recording, &w); });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (a.json) {
    std::printf("%s\n", summary_json(a, s, seconds).dump(2).c_str());
  } else {
    print_summary(a, s, seconds);
  }
}

}  // namespace

void add_export_command(CLI::App& app) {
  static ExportArgs a;
  CLI::App* e = app.add_subcommand(
      "export", "A recorded episode, or every run of a comparison, as an MCAP file for Foxglove");
  e->add_option("EPISODE_ID", a.episode, "The episode's id in the database (as Replay lists it)");
  e->add_option("--comparison", a.comparison,
                "Every run of this comparison instead (c3), each on topics under /<agent>");
  e->add_option("--db", a.db, "Episode database (read only)")->required();
  e->add_option("--out", a.out, "MCAP file to write (replaced at the end)")->required();
  e->add_flag("--json", a.json, "Print what was written as JSON");
  e->callback([] { run_export(a); });
}

}  // namespace skytopia::server::cli
