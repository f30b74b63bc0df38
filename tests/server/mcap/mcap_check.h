// An MCAP file read back and checked against the specification (https://mcap.dev/spec), written
// from the spec and not from server/mcap's writer, so that the tests hold the two apart.
//
//   std::vector<std::string> problems;
//   const testing::McapContents c = testing::read_mcap(bytes, &problems);
//   EXPECT_TRUE(problems.empty()) << problems[0];
//   EXPECT_EQ(c.messages.size(), 3u);
//
// What it checks, appending one line per problem: the magic at both ends; every record's length
// within the file (and within its chunk); a Header first and a Data End closing the data section
// with the CRC32 of every byte before it; each Chunk uncompressed, its size and CRC right, its
// times the least and greatest of its messages, and each message on a channel defined before it;
// after each chunk one Message Index per channel with messages there, whose entries are exactly
// those messages (offset and log time); the footer's summary_start just after Data End and its
// summary_offset_start at the Summary Offset records; summary records grouped by opcode, each
// group found by exactly one Summary Offset of its opcode and length; the summary CRC; one Chunk
// Index per chunk with the chunk's offset, length, times, sizes and Message Index offsets; the
// summary's Schemas and Channels equal to the data section's; and the Statistics counts and times.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace skytopia::testing {

struct McapSchema {
  std::string name, encoding, data;
};

struct McapChannel {
  uint16_t schema = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};

struct McapMessage {
  uint16_t channel = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0, publish_time = 0;
  std::string data;
};

/// The Statistics record's fields.
struct McapStatistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  uint64_t message_start_time = 0, message_end_time = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
};

struct McapContents {
  std::string profile, library;
  std::map<uint16_t, McapSchema> schemas;    ///< by id, from the data section
  std::map<uint16_t, McapChannel> channels;  ///< by id, from the data section
  std::vector<McapMessage> messages;         ///< in file order
  uint64_t chunks = 0;
  bool has_statistics = false;
  McapStatistics statistics;
};

/// Reads and checks `file`; every problem found is appended to `problems` (none: a valid file).
McapContents read_mcap(std::string_view file, std::vector<std::string>* problems);

}  // namespace skytopia::testing
