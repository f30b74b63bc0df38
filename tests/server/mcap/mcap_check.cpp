#include "tests/server/mcap/mcap_check.h"

#include <algorithm>
#include <optional>
#include <set>
#include <utility>

namespace skytopia::testing {
namespace {

constexpr std::string_view kMagic("\x89MCAP0\r\n", 8);
enum : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

std::string hex(uint8_t op) {
  static constexpr char kDigits[] = "0123456789abcdef";
  return std::string("0x") + kDigits[op >> 4] + kDigits[op & 15];
}

// CRC-32 as zlib computes it (reflected polynomial 0xEDB88320), one bit at a time: slow, and
// nothing shared with the writer's.
uint32_t crc32_bitwise(std::string_view bytes) {
  uint32_t crc = 0xFFFFFFFFu;
  for (unsigned char b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

// Little-endian fields read from a span; reading past its end sets failed() and yields zeros.
class Fields {
 public:
  explicit Fields(std::string_view b) : b_(b) {}
  template <typename T>
  T get() {
    if (b_.size() - at_ < sizeof(T) || failed_) {
      failed_ = true;
      return 0;
    }
    T v = 0;
    for (size_t i = 0; i < sizeof(T); ++i)
      v |= static_cast<T>(static_cast<T>(static_cast<unsigned char>(b_[at_ + i])) << (8 * i));
    at_ += sizeof(T);
    return v;
  }
  std::string_view bytes(uint64_t n) {
    if (failed_ || b_.size() - at_ < n) {
      failed_ = true;
      return {};
    }
    std::string_view out = b_.substr(at_, n);
    at_ += n;
    return out;
  }
  std::string string() { return std::string(bytes(get<uint32_t>())); }
  std::string_view rest() { return bytes(b_.size() - at_); }
  bool failed() const { return failed_; }
  size_t left() const { return b_.size() - at_; }

 private:
  std::string_view b_;
  size_t at_ = 0;
  bool failed_ = false;
};

struct Record {
  uint8_t op = 0;
  uint64_t offset = 0;  // of the opcode, from the start of what was walked
  uint64_t end = 0;     // one past the content
  std::string_view content;
};

// The record at `*at` in `b`, advancing `*at` past it; nullopt (with a problem) when it overruns.
std::optional<Record> next_record(std::string_view b, uint64_t* at, const std::string& where,
                                  std::vector<std::string>* problems) {
  if (b.size() - *at < 9) {
    problems->push_back(where + ": a record head at " + std::to_string(*at) + " overruns");
    return std::nullopt;
  }
  Fields head(b.substr(*at, 9));
  Record r;
  r.op = head.get<uint8_t>();
  const uint64_t length = head.get<uint64_t>();
  r.offset = *at;
  if (length > b.size() - *at - 9) {
    problems->push_back(where + ": record " + hex(r.op) + " at " + std::to_string(*at) +
                        " claims " + std::to_string(length) + " bytes, past the end");
    return std::nullopt;
  }
  r.content = b.substr(*at + 9, length);
  r.end = *at + 9 + length;
  *at = r.end;
  return r;
}

std::map<std::string, std::string> string_map(Fields* f) {
  Fields m(f->bytes(f->get<uint32_t>()));
  std::map<std::string, std::string> out;
  while (m.left() > 0 && !m.failed()) {
    std::string k = m.string();
    out[k] = m.string();
  }
  return out;
}

// The checker's state while it walks the file.
class Checker {
 public:
  Checker(std::string_view file, std::vector<std::string>* problems)
      : file_(file), problems_(problems) {}
  McapContents run();

 private:
  struct ChunkSeen {
    uint64_t offset, length, start, end, records_size;
    std::map<uint16_t, uint64_t> index_offsets;  // channel → its Message Index's file offset
    uint64_t index_length = 0;
  };

  void problem(const std::string& p) { problems_->push_back(p); }
  bool data_section(uint64_t* at);
  void schema(std::string_view content, std::map<uint16_t, McapSchema>* into);
  void channel(std::string_view content, std::map<uint16_t, McapChannel>* into);
  void chunk(const Record& r, uint64_t* at);
  void summary(uint64_t summary_start, uint64_t summary_offset_start, uint64_t footer_at);
  void chunk_index(std::string_view content);
  void statistics(std::string_view content);

  std::string_view file_;
  std::vector<std::string>* problems_;
  McapContents out_;
  std::vector<ChunkSeen> chunks_;
  std::set<uint64_t> indexed_chunks_;
  std::map<uint16_t, McapSchema> summary_schemas_;
  std::map<uint16_t, McapChannel> summary_channels_;
  uint64_t data_end_ = 0;  // offset just past Data End
};

void Checker::schema(std::string_view content, std::map<uint16_t, McapSchema>* into) {
  Fields f(content);
  const auto id = f.get<uint16_t>();
  McapSchema s;
  s.name = f.string();
  s.encoding = f.string();
  s.data = std::string(f.bytes(f.get<uint32_t>()));
  if (f.failed()) problem("schema record overruns its content");
  if (id == 0) problem("schema id 0");
  if (into->count(id) && (into->at(id).name != s.name || into->at(id).data != s.data))
    problem("schema " + std::to_string(id) + " defined twice, differently");
  (*into)[id] = std::move(s);
}

void Checker::channel(std::string_view content, std::map<uint16_t, McapChannel>* into) {
  Fields f(content);
  const auto id = f.get<uint16_t>();
  McapChannel c;
  c.schema = f.get<uint16_t>();
  c.topic = f.string();
  c.message_encoding = f.string();
  c.metadata = string_map(&f);
  if (f.failed()) problem("channel record overruns its content");
  if (c.schema != 0 && !out_.schemas.count(c.schema))
    problem("channel " + std::to_string(id) + " names schema " + std::to_string(c.schema) +
            " before it is defined");
  (*into)[id] = std::move(c);
}

void Checker::chunk(const Record& r, uint64_t* at) {
  Fields f(r.content);
  ChunkSeen seen{r.offset, r.end - r.offset, f.get<uint64_t>(), f.get<uint64_t>(), 0, {}, 0};
  const auto uncompressed_size = f.get<uint64_t>();
  const auto crc = f.get<uint32_t>();
  const std::string compression = f.string();
  const std::string_view records = f.bytes(f.get<uint64_t>());
  const std::string where = "chunk at " + std::to_string(r.offset);
  if (f.failed() || f.left() != 0) problem(where + ": fields do not fill the record exactly");
  if (!compression.empty()) problem(where + ": compression '" + compression + "'");
  if (uncompressed_size != records.size()) problem(where + ": uncompressed_size wrong");
  if (crc != 0 && crc != crc32_bitwise(records)) problem(where + ": CRC does not match");
  seen.records_size = records.size();

  // The chunk's messages by channel: offset in the records and log time.
  std::map<uint16_t, std::set<std::pair<uint64_t, uint64_t>>> in_chunk;
  std::optional<uint64_t> first, last;
  for (uint64_t in = 0; in < records.size();) {
    const std::optional<Record> inner = next_record(records, &in, where, problems_);
    if (!inner) return;
    if (inner->op == kSchema) {
      schema(inner->content, &out_.schemas);
    } else if (inner->op == kChannel) {
      channel(inner->content, &out_.channels);
    } else if (inner->op == kMessage) {
      Fields m(inner->content);
      McapMessage msg;
      msg.channel = m.get<uint16_t>();
      msg.sequence = m.get<uint32_t>();
      msg.log_time = m.get<uint64_t>();
      msg.publish_time = m.get<uint64_t>();
      msg.data = std::string(m.rest());
      if (m.failed()) problem(where + ": a message record is too short");
      if (!out_.channels.count(msg.channel))
        problem(where + ": a message on channel " + std::to_string(msg.channel) +
                " before the channel is defined");
      in_chunk[msg.channel].insert({inner->offset, msg.log_time});
      first = std::min(first.value_or(msg.log_time), msg.log_time);
      last = std::max(last.value_or(msg.log_time), msg.log_time);
      out_.messages.push_back(std::move(msg));
    } else {
      problem(where + ": record " + hex(inner->op) + " inside a chunk");
    }
  }
  if (seen.start != first.value_or(0) || seen.end != last.value_or(0))
    problem(where + ": message_start_time/end_time are not its messages' least and greatest");

  // The Message Index records that follow: one per channel, exactly its messages.
  const uint64_t index_start = *at;
  while (*at < file_.size()) {
    uint64_t probe = *at;
    const std::optional<Record> index = next_record(file_, &probe, where, problems_);
    if (!index || index->op != kMessageIndex) break;
    *at = probe;
    Fields mi(index->content);
    const auto channel = mi.get<uint16_t>();
    Fields entries(mi.bytes(mi.get<uint32_t>()));
    if (mi.failed() || mi.left() != 0) problem(where + ": a message index overruns");
    std::set<std::pair<uint64_t, uint64_t>> listed;
    while (entries.left() > 0 && !entries.failed()) {
      const auto time = entries.get<uint64_t>();
      listed.insert({entries.get<uint64_t>(), time});
    }
    if (listed != in_chunk[channel])
      problem(where + ": message index of channel " + std::to_string(channel) +
              " does not list exactly its messages (offset, log time)");
    if (seen.index_offsets.count(channel))
      problem(where + ": two message indexes for channel " + std::to_string(channel));
    seen.index_offsets[channel] = index->offset;
  }
  seen.index_length = *at - index_start;
  for (const auto& [channel, messages] : in_chunk)
    if (!messages.empty() && !seen.index_offsets.count(channel))
      problem(where + ": no message index for channel " + std::to_string(channel));
  chunks_.push_back(seen);
  ++out_.chunks;
}

bool Checker::data_section(uint64_t* at) {
  while (*at < file_.size()) {
    const std::optional<Record> r = next_record(file_, at, "data section", problems_);
    if (!r) return false;
    switch (r->op) {
      case kSchema:
        schema(r->content, &out_.schemas);
        break;
      case kChannel:
        channel(r->content, &out_.channels);
        break;
      case kChunk:
        chunk(*r, at);
        break;
      case kDataEnd: {
        Fields f(r->content);
        const auto crc = f.get<uint32_t>();
        if (f.failed()) problem("data end record too short");
        if (crc != 0 && crc != crc32_bitwise(file_.substr(0, r->offset)))
          problem("data end: data_section_crc does not match the bytes before it");
        data_end_ = r->end;
        return true;
      }
      case kMessage:
      case kAttachment:
      case kMetadata:
        break;  // allowed, and this writer has none outside chunks
      default:
        problem("record " + hex(r->op) + " at " + std::to_string(r->offset) +
                " in the data section");
    }
  }
  problem("no data end record");
  return false;
}

void Checker::chunk_index(std::string_view content) {
  Fields f(content);
  const auto start = f.get<uint64_t>(), end = f.get<uint64_t>();
  const auto offset = f.get<uint64_t>(), length = f.get<uint64_t>();
  std::map<uint16_t, uint64_t> index_offsets;
  Fields m(f.bytes(f.get<uint32_t>()));
  while (m.left() > 0 && !m.failed()) {
    const auto channel = m.get<uint16_t>();
    index_offsets[channel] = m.get<uint64_t>();
  }
  const auto index_length = f.get<uint64_t>();
  const std::string compression = f.string();
  const auto compressed = f.get<uint64_t>(), uncompressed = f.get<uint64_t>();
  const std::string where = "chunk index for offset " + std::to_string(offset);
  if (f.failed() || m.failed()) problem(where + ": overruns its record");
  const auto it = std::find_if(chunks_.begin(), chunks_.end(),
                               [&](const ChunkSeen& c) { return c.offset == offset; });
  if (it == chunks_.end()) {
    problem(where + ": no chunk record starts there");
    return;
  }
  if (!indexed_chunks_.insert(offset).second) problem(where + ": the chunk is indexed twice");
  if (it->length != length) problem(where + ": chunk_length wrong");
  if (it->start != start || it->end != end) problem(where + ": times differ from the chunk's");
  if (it->index_offsets != index_offsets) problem(where + ": message_index_offsets wrong");
  if (it->index_length != index_length) problem(where + ": message_index_length wrong");
  if (!compression.empty() || compressed != it->records_size || uncompressed != it->records_size)
    problem(where + ": compression or sizes differ from the chunk's");
}

void Checker::statistics(std::string_view content) {
  Fields f(content);
  McapStatistics& s = out_.statistics;
  s.message_count = f.get<uint64_t>();
  s.schema_count = f.get<uint16_t>();
  s.channel_count = f.get<uint32_t>();
  s.attachment_count = f.get<uint32_t>();
  s.metadata_count = f.get<uint32_t>();
  s.chunk_count = f.get<uint32_t>();
  s.message_start_time = f.get<uint64_t>();
  s.message_end_time = f.get<uint64_t>();
  Fields m(f.bytes(f.get<uint32_t>()));
  while (m.left() > 0 && !m.failed()) {
    const auto channel = m.get<uint16_t>();
    s.channel_message_counts[channel] = m.get<uint64_t>();
  }
  if (f.failed() || m.failed()) problem("statistics record overruns");
  if (out_.has_statistics) problem("two statistics records");
  out_.has_statistics = true;

  std::map<uint16_t, uint64_t> counts;
  for (const auto& [id, c] : out_.channels) counts[id] = 0;
  uint64_t first = 0, last = 0;
  for (size_t i = 0; i < out_.messages.size(); ++i) {
    const McapMessage& msg = out_.messages[i];
    ++counts[msg.channel];
    first = i ? std::min(first, msg.log_time) : msg.log_time;
    last = i ? std::max(last, msg.log_time) : msg.log_time;
  }
  if (s.message_count != out_.messages.size()) problem("statistics: message_count wrong");
  if (s.schema_count != out_.schemas.size()) problem("statistics: schema_count wrong");
  if (s.channel_count != out_.channels.size()) problem("statistics: channel_count wrong");
  if (s.chunk_count != out_.chunks) problem("statistics: chunk_count wrong");
  if (s.attachment_count != 0 || s.metadata_count != 0)
    problem("statistics: attachments or metadata counted, none written");
  if (s.message_start_time != first || s.message_end_time != last)
    problem("statistics: message start or end time wrong");
  for (const auto& [id, n] : s.channel_message_counts)
    if (counts[id] != n) problem("statistics: channel " + std::to_string(id) + " count wrong");
}

void Checker::summary(uint64_t summary_start, uint64_t summary_offset_start, uint64_t footer_at) {
  // Groups of consecutive records with one opcode: opcode → (start, length).
  std::map<uint8_t, std::pair<uint64_t, uint64_t>> groups;
  std::string_view summary = file_.substr(0, summary_offset_start);
  uint8_t previous = 0;
  for (uint64_t at = summary_start; at < summary_offset_start;) {
    const std::optional<Record> r = next_record(summary, &at, "summary section", problems_);
    if (!r) return;
    if (r->op != previous && groups.count(r->op))
      problem("summary: records of opcode " + hex(r->op) + " are not grouped");
    if (r->op != previous) groups[r->op] = {r->offset, 0};
    groups[r->op].second = r->end - groups[r->op].first;
    previous = r->op;
    if (r->op == kSchema) {
      schema(r->content, &summary_schemas_);
    } else if (r->op == kChannel) {
      channel(r->content, &summary_channels_);
    } else if (r->op == kChunkIndex) {
      chunk_index(r->content);
    } else if (r->op == kStatistics) {
      statistics(r->content);
    } else if (r->op != kAttachmentIndex && r->op != kMetadataIndex) {
      problem("summary: record " + hex(r->op) + " not allowed there");
    }
  }
  if (indexed_chunks_.size() != chunks_.size()) problem("summary: a chunk has no chunk index");
  if (summary_schemas_.size() != out_.schemas.size())
    problem("summary: its schemas differ from the data section's");
  for (const auto& [id, s] : summary_schemas_)
    if (!out_.schemas.count(id) || out_.schemas.at(id).data != s.data)
      problem("summary: schema " + std::to_string(id) + " differs from the data section's");
  if (summary_channels_.size() != out_.channels.size())
    problem("summary: its channels differ from the data section's");
  for (const auto& [id, c] : summary_channels_)
    if (!out_.channels.count(id) || out_.channels.at(id).topic != c.topic ||
        out_.channels.at(id).metadata != c.metadata)
      problem("summary: channel " + std::to_string(id) + " differs from the data section's");

  // Each Summary Offset finds one whole group of its opcode, and every group has one.
  std::set<uint8_t> found;
  std::string_view offsets = file_.substr(0, footer_at);
  for (uint64_t at = summary_offset_start; at < footer_at;) {
    const std::optional<Record> r = next_record(offsets, &at, "summary offset section", problems_);
    if (!r) return;
    Fields f(r->content);
    const auto op = f.get<uint8_t>();
    const auto start = f.get<uint64_t>(), length = f.get<uint64_t>();
    if (r->op != kSummaryOffset || f.failed()) {
      problem("summary offset section: a record that is not a summary offset");
      continue;
    }
    const auto g = groups.find(op);
    if (g == groups.end() || g->second != std::make_pair(start, length))
      problem("summary offset for opcode " + hex(op) + " does not point at exactly its group");
    found.insert(op);
  }
  for (const auto& [op, where] : groups)
    if (!found.count(op)) problem("summary: no summary offset for opcode " + hex(op));
}

McapContents Checker::run() {
  constexpr uint64_t kFooterRecord = 9 + 8 + 8 + 4;
  if (file_.size() < 2 * kMagic.size() + kFooterRecord || file_.substr(0, 8) != kMagic ||
      file_.substr(file_.size() - 8) != kMagic) {
    problem("no MCAP magic at both ends");
    return out_;
  }
  uint64_t at = 8;
  const std::optional<Record> header = next_record(file_, &at, "header", problems_);
  if (!header || header->op != kHeader) {
    problem("the first record is not a header");
    return out_;
  }
  Fields h(header->content);
  out_.profile = h.string();
  out_.library = h.string();
  if (h.failed()) problem("header overruns its record");
  if (!data_section(&at)) return out_;

  const uint64_t footer_at = file_.size() - 8 - kFooterRecord;
  uint64_t probe = footer_at;
  const std::optional<Record> footer = next_record(file_, &probe, "footer", problems_);
  if (!footer || footer->op != kFooter || footer->end != file_.size() - 8) {
    problem("no footer record just before the closing magic");
    return out_;
  }
  Fields f(footer->content);
  const auto summary_start = f.get<uint64_t>(), summary_offset_start = f.get<uint64_t>();
  const auto summary_crc = f.get<uint32_t>();
  if (summary_start != data_end_) problem("footer: summary_start is not just after data end");
  if (summary_offset_start < summary_start || summary_offset_start > footer_at) {
    problem("footer: summary_offset_start outside the summary");
    return out_;
  }
  // The CRC runs from the summary to the footer's summary_offset_start field, inclusive.
  const uint64_t crc_end = footer_at + 9 + 16;
  if (summary_crc != 0 &&
      summary_crc != crc32_bitwise(file_.substr(summary_start, crc_end - summary_start)))
    problem("footer: summary_crc does not match");
  summary(summary_start, summary_offset_start, footer_at);
  return out_;
}

}  // namespace

McapContents read_mcap(std::string_view file, std::vector<std::string>* problems) {
  return Checker(file, problems).run();
}

}  // namespace skytopia::testing
