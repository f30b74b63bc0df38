// A writer of MCAP files (https://mcap.dev/spec), the recording format Foxglove and Lichtblick
// open.
//
//   mcap::Summary s = mcap::write_mcap_file("run.mcap", [](mcap::McapWriter& w) {
//     const uint16_t schema = w.add_schema("foxglove.PoseInFrame", "jsonschema", schema_text);
//     const uint16_t pose = w.add_channel(schema, "/pose", "json");
//     w.add_message(pose, /*log_time=*/20'000'000, R"({"frame_id":"world",...})");
//   });                                   // temporary file beside run.mcap, renamed at the end
//   std::printf("%llu messages\n", (unsigned long long)s.messages);
//
// What it writes. Magic, a Header, then the data section as uncompressed Chunks (compression "")
// of about Options::chunk_size bytes, each followed by one Message Index per channel that has a
// message in it; Schema and Channel records go into the chunk open when they are added, before any
// message that uses them. Data End carries the CRC32 of every byte before it. The summary section
// holds the Schemas, the Channels, one Chunk Index per chunk and a Statistics record, each group
// found by a Summary Offset record, and the Footer carries the summary CRC. CRC32 is zlib's.
//
// Messages may come in any order of log time; a chunk's start and end times are its smallest and
// largest. A message's sequence number is its index on its channel, its publish time its log time.
// A writer that throws is unusable; write_mcap_file then removes the temporary file, so a failed
// export leaves whatever was at `path` before.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace skytopia::server::mcap {

struct Options {
  std::string profile{};                ///< the Header's profile; empty: none of the well-known
  std::string library = "skytopia";     ///< the Header's library
  size_t chunk_size = size_t{1} << 20;  ///< a chunk is closed once its records reach this size
};

/// What a channel holds once the file is written.
struct ChannelSummary {
  uint16_t id = 0;
  std::string topic;
  std::string schema;  ///< the schema's name, empty for a channel without one
  uint64_t messages = 0;
  uint64_t first_log_time = 0, last_log_time = 0;  ///< ns; 0 when it has no message
};

/// The file as written: what the Statistics record says, and its size.
struct Summary {
  std::vector<ChannelSummary> channels;  ///< by id
  uint64_t messages = 0;
  uint64_t chunks = 0;
  uint64_t bytes = 0;  ///< the whole file
  uint64_t first_log_time = 0, last_log_time = 0;
};

class McapWriter {
 public:
  /// Writes the magic and the Header to `out` at once. `out` must outlive the writer.
  explicit McapWriter(std::ostream* out, Options options = {});
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// A schema for channels to name; ids count from 1 (0 means "no schema" in MCAP).
  uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  /// A channel on `schema` (0 for none); ids count from 1.
  uint16_t add_channel(uint16_t schema, std::string_view topic, std::string_view message_encoding,
                       const std::map<std::string, std::string>& metadata = {});
  /// One message on `channel`, logged at `log_time` ns.
  void add_message(uint16_t channel, uint64_t log_time, std::string_view data);
  /// Closes the last chunk and writes Data End, the summary, the Footer and the closing magic;
  /// nothing may be added afterwards. The writer never checks `out`'s state: its owner does, as
  /// write_mcap_file does.
  Summary finish();

 private:
  struct State;
  std::unique_ptr<State> s_;
};

/// Writes an MCAP file through `fill` into a temporary file beside `path` and renames it to `path`
/// once finished. Throws core::InputError naming `path` when it cannot be created or written
/// (the temporary file is then removed); exceptions from `fill` pass through after the same
/// clean-up.
Summary write_mcap_file(const std::string& path, const std::function<void(McapWriter&)>& fill,
                        const Options& options = {});

}  // namespace skytopia::server::mcap
