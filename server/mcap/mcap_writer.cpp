#include "server/mcap/mcap_writer.h"

#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <utility>

#include "engine/core/error.h"

namespace skytopia::server::mcap {
namespace {

enum Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

constexpr std::string_view kMagic("\x89MCAP0\r\n", 8);
// Opcode and the uint64 content length in front of every record.
constexpr size_t kRecordHead = 9;

// Little-endian fields appended to a byte string, as the spec's Serialization section says.
template <typename T>
void put(std::string* b, T v) {
  for (size_t i = 0; i < sizeof(T); ++i) b->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

uint32_t checked_u32(size_t n) {
  SKY_DEMAND(n <= std::numeric_limits<uint32_t>::max());
  return static_cast<uint32_t>(n);
}

void put_string(std::string* b, std::string_view s) {
  put<uint32_t>(b, checked_u32(s.size()));
  b->append(s);
}

// Starts a record in `b`; end_record fills in its length once the content is there.
size_t begin_record(std::string* b, Opcode op) {
  const size_t at = b->size();
  b->push_back(static_cast<char>(op));
  put<uint64_t>(b, 0);
  return at;
}

void set_length(std::string* b, size_t at, uint64_t length) {
  for (size_t i = 0; i < 8; ++i) (*b)[at + 1 + i] = static_cast<char>((length >> (8 * i)) & 0xFF);
}

void end_record(std::string* b, size_t at) { set_length(b, at, b->size() - at - kRecordHead); }

// A Map or Array field: its uint32 byte length, then `n` entries of `entry_bytes` each.
void put_length(std::string* b, size_t n, size_t entry_bytes) {
  put<uint32_t>(b, checked_u32(n * entry_bytes));
}

uint32_t crc_of(std::string_view bytes, uLong crc = crc32_z(0, nullptr, 0)) {
  return static_cast<uint32_t>(
      crc32_z(crc, reinterpret_cast<const Bytef*>(bytes.data()), bytes.size()));
}

}  // namespace

struct McapWriter::State {
  std::ostream* out;
  Options options;
  uint64_t offset = 0;  // bytes written so far
  // Data End carries the CRC of everything before it; the Footer that of the summary on.
  enum class Section { kData, kSummary, kOutside } section = Section::kData;
  uLong data_crc = crc32_z(0, nullptr, 0), summary_crc = crc32_z(0, nullptr, 0);

  std::string schemas, channel_records, chunk_indexes;  // the summary's groups
  std::vector<std::string> schema_names;                // by id - 1
  std::vector<ChannelSummary> channels;                 // by id - 1

  // The open chunk: its records, times and per-channel (log time, offset in the records).
  std::string chunk;
  uint64_t chunk_start = 0, chunk_end = 0;
  bool chunk_has_messages = false;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index;

  Summary summary;
  bool finished = false;
  std::string scratch;

  void write(std::string_view bytes) {
    out->write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    offset += bytes.size();
    if (section == Section::kData) data_crc = crc_of(bytes, data_crc);
    if (section == Section::kSummary) summary_crc = crc_of(bytes, summary_crc);
  }
  void close_chunk();
  uint64_t write_message_indexes();
  void write_group(Opcode op, const std::string& records, std::string* offsets);
  void write_statistics(std::string* offsets);
};

uint64_t McapWriter::State::write_message_indexes() {
  const uint64_t start = offset;
  std::vector<std::pair<uint16_t, uint64_t>> where;  // channel, offset of its Message Index
  for (const auto& [channel, entries] : chunk_index) {
    where.emplace_back(channel, offset);
    scratch.clear();
    const size_t at = begin_record(&scratch, kMessageIndex);
    put<uint16_t>(&scratch, channel);
    put_length(&scratch, entries.size(), 16);
    for (const auto& [log_time, in_chunk] : entries) {
      put<uint64_t>(&scratch, log_time);
      put<uint64_t>(&scratch, in_chunk);
    }
    end_record(&scratch, at);
    write(scratch);
  }
  // message_index_offsets, then message_index_length, as the Chunk Index lists them.
  put_length(&chunk_indexes, where.size(), 10);
  for (const auto& [channel, at] : where) {
    put<uint16_t>(&chunk_indexes, channel);
    put<uint64_t>(&chunk_indexes, at);
  }
  return offset - start;
}

void McapWriter::State::close_chunk() {
  if (chunk.empty()) return;
  const uint64_t chunk_offset = offset;
  const uint64_t start = chunk_has_messages ? chunk_start : 0;
  const uint64_t end = chunk_has_messages ? chunk_end : 0;
  scratch.clear();
  const size_t at = begin_record(&scratch, kChunk);
  put<uint64_t>(&scratch, start);
  put<uint64_t>(&scratch, end);
  put<uint64_t>(&scratch, chunk.size());
  put<uint32_t>(&scratch, crc_of(chunk));
  put_string(&scratch, "");  // no compression
  put<uint64_t>(&scratch, chunk.size());
  // The length covers the records that follow the head, written without copying them.
  set_length(&scratch, at, scratch.size() - at - kRecordHead + chunk.size());
  write(scratch);
  write(chunk);
  const uint64_t chunk_length = offset - chunk_offset;

  const size_t index_at = begin_record(&chunk_indexes, kChunkIndex);
  put<uint64_t>(&chunk_indexes, start);
  put<uint64_t>(&chunk_indexes, end);
  put<uint64_t>(&chunk_indexes, chunk_offset);
  put<uint64_t>(&chunk_indexes, chunk_length);
  const uint64_t index_length = write_message_indexes();
  put<uint64_t>(&chunk_indexes, index_length);
  put_string(&chunk_indexes, "");
  put<uint64_t>(&chunk_indexes, chunk.size());  // compressed_size: the records as stored
  put<uint64_t>(&chunk_indexes, chunk.size());
  end_record(&chunk_indexes, index_at);

  ++summary.chunks;
  chunk.clear();
  chunk_index.clear();
  chunk_has_messages = false;
}

// One summary group and the Summary Offset record that finds it.
void McapWriter::State::write_group(Opcode op, const std::string& records, std::string* offsets) {
  if (records.empty()) return;
  const size_t at = begin_record(offsets, kSummaryOffset);
  put<uint8_t>(offsets, op);
  put<uint64_t>(offsets, offset);
  put<uint64_t>(offsets, records.size());
  end_record(offsets, at);
  write(records);
}

void McapWriter::State::write_statistics(std::string* offsets) {
  std::string b;
  const size_t at = begin_record(&b, kStatistics);
  put<uint64_t>(&b, summary.messages);
  SKY_DEMAND(schema_names.size() <= std::numeric_limits<uint16_t>::max());
  put<uint16_t>(&b, static_cast<uint16_t>(schema_names.size()));
  put<uint32_t>(&b, checked_u32(channels.size()));
  put<uint32_t>(&b, 0);  // attachments
  put<uint32_t>(&b, 0);  // metadata
  put<uint32_t>(&b, checked_u32(summary.chunks));
  put<uint64_t>(&b, summary.first_log_time);
  put<uint64_t>(&b, summary.last_log_time);
  put_length(&b, channels.size(), 10);
  for (const ChannelSummary& c : channels) {
    put<uint16_t>(&b, c.id);
    put<uint64_t>(&b, c.messages);
  }
  end_record(&b, at);
  write_group(kStatistics, b, offsets);
}

McapWriter::McapWriter(std::ostream* out, Options options) : s_(std::make_unique<State>()) {
  s_->out = out;
  s_->options = std::move(options);
  std::string b(kMagic);
  const size_t at = begin_record(&b, kHeader);
  put_string(&b, s_->options.profile);
  put_string(&b, s_->options.library);
  end_record(&b, at);
  s_->write(b);
}

McapWriter::~McapWriter() = default;

uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding,
                                std::string_view data) {
  SKY_DEMAND(!s_->finished);
  SKY_DEMAND(s_->schema_names.size() < std::numeric_limits<uint16_t>::max());
  const auto id = static_cast<uint16_t>(s_->schema_names.size() + 1);
  s_->schema_names.emplace_back(name);
  std::string b;
  const size_t at = begin_record(&b, kSchema);
  put<uint16_t>(&b, id);
  put_string(&b, name);
  put_string(&b, encoding);
  put_string(&b, data);
  end_record(&b, at);
  s_->chunk += b;
  s_->schemas += b;
  return id;
}

uint16_t McapWriter::add_channel(uint16_t schema, std::string_view topic,
                                 std::string_view message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  SKY_DEMAND(!s_->finished);
  SKY_DEMAND(schema <= s_->schema_names.size());
  SKY_DEMAND(s_->channels.size() < std::numeric_limits<uint16_t>::max());
  const auto id = static_cast<uint16_t>(s_->channels.size() + 1);
  ChannelSummary& c = s_->channels.emplace_back();
  c.id = id;
  c.topic = topic;
  c.schema = schema ? s_->schema_names[schema - 1] : std::string();
  std::string b;
  const size_t at = begin_record(&b, kChannel);
  put<uint16_t>(&b, id);
  put<uint16_t>(&b, schema);
  put_string(&b, topic);
  put_string(&b, message_encoding);
  size_t map_bytes = 0;
  for (const auto& [k, v] : metadata) map_bytes += 8 + k.size() + v.size();
  put<uint32_t>(&b, checked_u32(map_bytes));
  for (const auto& [k, v] : metadata) {
    put_string(&b, k);
    put_string(&b, v);
  }
  end_record(&b, at);
  s_->chunk += b;
  s_->channel_records += b;
  return id;
}

void McapWriter::add_message(uint16_t channel, uint64_t log_time, std::string_view data) {
  State& s = *s_;
  SKY_DEMAND(!s.finished);
  SKY_DEMAND(channel >= 1 && channel <= s.channels.size());
  ChannelSummary& c = s.channels[channel - 1];
  s.chunk_index[channel].emplace_back(log_time, s.chunk.size());
  const size_t at = begin_record(&s.chunk, kMessage);
  put<uint16_t>(&s.chunk, channel);
  put<uint32_t>(&s.chunk, static_cast<uint32_t>(c.messages));  // wraps after 2^32, as it may
  put<uint64_t>(&s.chunk, log_time);
  put<uint64_t>(&s.chunk, log_time);
  s.chunk.append(data);
  end_record(&s.chunk, at);

  s.chunk_start = s.chunk_has_messages ? std::min(s.chunk_start, log_time) : log_time;
  s.chunk_end = s.chunk_has_messages ? std::max(s.chunk_end, log_time) : log_time;
  s.chunk_has_messages = true;
  c.first_log_time = c.messages ? std::min(c.first_log_time, log_time) : log_time;
  c.last_log_time = c.messages ? std::max(c.last_log_time, log_time) : log_time;
  ++c.messages;
  Summary& all = s.summary;
  all.first_log_time = all.messages ? std::min(all.first_log_time, log_time) : log_time;
  all.last_log_time = all.messages ? std::max(all.last_log_time, log_time) : log_time;
  ++all.messages;
  if (s.chunk.size() >= s.options.chunk_size) s.close_chunk();
}

Summary McapWriter::finish() {
  State& s = *s_;
  SKY_DEMAND(!s.finished);
  s.finished = true;
  s.close_chunk();

  s.section = State::Section::kOutside;
  std::string b;
  size_t at = begin_record(&b, kDataEnd);
  put<uint32_t>(&b, static_cast<uint32_t>(s.data_crc));
  end_record(&b, at);
  s.write(b);

  s.section = State::Section::kSummary;
  const uint64_t summary_start = s.offset;
  std::string offsets;
  s.write_group(kSchema, s.schemas, &offsets);
  s.write_group(kChannel, s.channel_records, &offsets);
  s.write_group(kChunkIndex, s.chunk_indexes, &offsets);
  s.write_statistics(&offsets);
  const uint64_t summary_offset_start = s.offset;
  s.write(offsets);

  // The summary CRC runs up to the footer's summary_offset_start field, its own field excluded.
  b.clear();
  at = begin_record(&b, kFooter);
  put<uint64_t>(&b, summary_start);
  put<uint64_t>(&b, summary_offset_start);
  const size_t crc_at = b.size();
  put<uint32_t>(&b, 0);
  end_record(&b, at);
  s.write(std::string_view(b).substr(0, crc_at));
  s.section = State::Section::kOutside;
  b.resize(crc_at);
  put<uint32_t>(&b, static_cast<uint32_t>(s.summary_crc));
  s.write(std::string_view(b).substr(crc_at));
  s.write(kMagic);

  s.summary.channels = s.channels;
  s.summary.bytes = s.offset;
  return s.summary;
}

Summary write_mcap_file(const std::string& path, const std::function<void(McapWriter&)>& fill,
                        const Options& options) {
  namespace fs = std::filesystem;
  const std::string tmp = path + ".tmp-" + std::to_string(getpid());
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out)
    throw core::InputError(path, std::string("cannot write there: ") + std::strerror(errno));
  struct RemoveUnlessKept {
    const std::string& tmp;
    bool keep = false;
    ~RemoveUnlessKept() {
      std::error_code ec;
      if (!keep) fs::remove(tmp, ec);
    }
  } cleanup{tmp};
  McapWriter writer(&out, options);
  fill(writer);
  Summary summary = writer.finish();
  out.close();
  if (!out) throw core::InputError(path, std::string("writing failed: ") + std::strerror(errno));
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw core::InputError(path, "cannot replace it: " + ec.message());
  cleanup.keep = true;
  return summary;
}

}  // namespace skytopia::server::mcap
