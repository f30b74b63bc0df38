#include "engine/scene/ply_format.h"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <utility>

#include "engine/core/error.h"
#include "engine/scene/file_io.h"

namespace skytopia::scene {
namespace {

using core::InputError;

bool parse_type(std::string_view s, PlyType* type) {
  static constexpr std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [name, t] : kNames) {
    if (s == name) {
      *type = t;
      return true;
    }
  }
  return false;
}

template <typename T>
T load(const char* p, bool swap) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if (swap) {
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  }
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

double load_scalar(const char* p, PlyType type, bool swap) {
  switch (type) {
    case PlyType::kInt8:
      return load<int8_t>(p, false);
    case PlyType::kUint8:
      return load<uint8_t>(p, false);
    case PlyType::kInt16:
      return load<int16_t>(p, swap);
    case PlyType::kUint16:
      return load<uint16_t>(p, swap);
    case PlyType::kInt32:
      return load<int32_t>(p, swap);
    case PlyType::kUint32:
      return load<uint32_t>(p, swap);
    case PlyType::kFloat32:
      return load<float>(p, swap);
    case PlyType::kFloat64:
      return load<double>(p, swap);
  }
  return 0.0;
}

bool swap_needed(PlyFormat format) {
  const bool file_big = format == PlyFormat::kBinaryBigEndian;
  return file_big != (std::endian::native == std::endian::big);
}

// Reads the values of one element in order, in either encoding, checking every read against the end
// of the data. Errors name the element, row and property being read.
class Cursor {
 public:
  Cursor(std::span<const char> bytes, size_t pos, PlyFormat format, const std::string& source,
         const PlyElement& element)
      : data_(bytes.data()),
        pos_(pos),
        end_(bytes.size()),
        ascii_(format == PlyFormat::kAscii),
        swap_(swap_needed(format)),
        source_(source),
        element_(element) {}

  void at(uint64_t row, const PlyProperty& property) {
    row_ = row;
    property_ = &property;
  }
  size_t pos() const { return pos_; }

  double value(PlyType type) {
    if (!ascii_) {
      const size_t size = ply_type_size(type);
      if (end_ - pos_ < size) fail("file is truncated");
      const double v = load_scalar(data_ + pos_, type, swap_);
      pos_ += size;
      return v;
    }
    const std::string_view word = token();
    std::string_view digits = word;
    if (!digits.empty() && digits[0] == '+') digits.remove_prefix(1);
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
    if (ec != std::errc() || ptr != digits.data() + digits.size()) {
      fail("expected a number, found " + quote_input(word));
    }
    return v;
  }

  // ASCII values are still parsed, so that a malformed file fails whichever properties are read.
  void skip(PlyType type) {
    if (ascii_) {
      value(type);
    } else {
      const size_t size = ply_type_size(type);
      if (end_ - pos_ < size) fail("file is truncated");
      pos_ += size;
    }
  }

  int64_t integer(PlyType type) {
    const double v = value(type);
    if (v != std::floor(v) || std::abs(v) > 9.0e15) fail("expected an integer");
    return static_cast<int64_t>(v);
  }

  // Item count of a list, checked so that the items can still fit in the data.
  uint64_t list_count(const PlyProperty& list) {
    const int64_t n = integer(list.count_type);
    if (n < 0) fail("list has a negative length " + std::to_string(n));
    // An ASCII item takes a character and a separator, except perhaps the file's last.
    const uint64_t room = ascii_ ? (end_ - pos_ + 1) / 2 : (end_ - pos_) / ply_type_size(list.type);
    if (static_cast<uint64_t>(n) > room) {
      fail("list of " + std::to_string(n) + " items runs past the end of the file");
    }
    return static_cast<uint64_t>(n);
  }

 private:
  std::string_view token() {
    while (pos_ < end_ && is_space(data_[pos_])) ++pos_;
    if (pos_ == end_) fail("file is truncated");
    const size_t begin = pos_;
    while (pos_ < end_ && !is_space(data_[pos_])) ++pos_;
    return {data_ + begin, pos_ - begin};
  }
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

  [[noreturn]] void fail(const std::string& problem) const {
    throw InputError(source_, problem + " (element '" + element_.name + "', row " +
                                  std::to_string(row_) + ", property '" + property_->name + "')");
  }

  const char* data_;
  size_t pos_;
  size_t end_;
  bool ascii_;
  bool swap_;
  const std::string& source_;
  const PlyElement& element_;
  uint64_t row_ = 0;
  const PlyProperty* property_ = nullptr;
};

// Offset of the "end_header" line, or npos. Any "\nend_header" followed by a line end or the end of
// the file counts: the header lines before it are checked one by one afterwards.
size_t find_end_header(std::string_view bytes) {
  constexpr std::string_view kKey = "\nend_header";
  for (size_t k = bytes.find(kKey); k != std::string_view::npos; k = bytes.find(kKey, k + 1)) {
    const std::string_view rest = bytes.substr(k + kKey.size());
    if (rest.empty() || rest.starts_with('\n') || rest.starts_with("\r\n") || rest == "\r") {
      return k + 1;
    }
  }
  return std::string_view::npos;
}

}  // namespace

int ply_type_size(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

bool ply_type_is_integer(PlyType type) {
  return type != PlyType::kFloat32 && type != PlyType::kFloat64;
}

const char* ply_type_name(PlyType type) {
  static constexpr const char* kNames[] = {"char", "uchar", "short", "ushort",
                                           "int",  "uint",  "float", "double"};
  return kNames[static_cast<int>(type)];
}

int PlyElement::find(std::string_view property) const {
  for (size_t i = 0; i < properties.size(); ++i) {
    if (properties[i].name == property) return static_cast<int>(i);
  }
  return -1;
}

uint64_t PlyElement::min_row_bytes() const {
  uint64_t bytes = 0;
  for (const auto& p : properties) bytes += ply_type_size(p.is_list ? p.count_type : p.type);
  return bytes;
}

bool PlyElement::has_lists() const {
  for (const auto& p : properties) {
    if (p.is_list) return true;
  }
  return false;
}

const PlyElement* PlyHeader::find(std::string_view element) const {
  for (const auto& e : elements) {
    if (e.name == element) return &e;
  }
  return nullptr;
}

PlyHeader parse_ply_header(std::string_view bytes, const std::string& source) {
  if (!bytes.starts_with("ply\n") && !bytes.starts_with("ply\r\n")) {
    throw InputError(source, "not a PLY file (it does not start with a 'ply' line)");
  }
  // The end is found first, so that binary data is never parsed as header lines.
  const size_t header_end = find_end_header(bytes);
  if (header_end == std::string_view::npos) {
    throw InputError(source, "header has no end_header line");
  }
  PlyHeader header;
  const size_t header_eol = bytes.find('\n', header_end);
  header.data_offset = header_eol == std::string_view::npos ? bytes.size() : header_eol + 1;
  bool has_format = false;
  int line_no = 1;
  for (size_t pos = bytes.find('\n') + 1; pos < header_end;) {
    const size_t eol = bytes.find('\n', pos);
    std::string_view line = bytes.substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = eol + 1;
    ++line_no;
    const auto fail = [&](const std::string& problem) -> InputError {
      return InputError(source, "header line " + std::to_string(line_no) + ": " + problem);
    };

    // Names from the header go into error messages, which must stay printable and on one line.
    for (const char c : line) {
      if ((static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f) {
        throw fail("has a control character");
      }
    }
    const std::vector<std::string_view> w = split_words(line);
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() != 3) throw fail("expected 'format <encoding> 1.0'");
      if (w[1] == "ascii") {
        header.format = PlyFormat::kAscii;
      } else if (w[1] == "binary_little_endian") {
        header.format = PlyFormat::kBinaryLittleEndian;
      } else if (w[1] == "binary_big_endian") {
        header.format = PlyFormat::kBinaryBigEndian;
      } else {
        throw fail("unknown format " + quote_input(w[1]) +
                   " (expected ascii, binary_little_endian or binary_big_endian)");
      }
      if (w[2] != "1.0") {
        throw fail("unsupported PLY version " + quote_input(w[2]) + " (expected 1.0)");
      }
      has_format = true;
    } else if (w[0] == "element") {
      if (w.size() != 3) throw fail("expected 'element <name> <count>'");
      PlyElement element;
      element.name = std::string(w[1]);
      const auto [ptr, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), element.count);
      if (ec != std::errc() || ptr != w[2].data() + w[2].size()) {
        throw fail("element " + quote_input(w[1]) + " has count " + quote_input(w[2]) +
                   ", not a non-negative integer below 2^64");
      }
      if (header.find(element.name)) throw fail("element " + quote_input(w[1]) + " appears twice");
      header.elements.push_back(std::move(element));
    } else if (w[0] == "property") {
      if (header.elements.empty()) throw fail("property before any element");
      PlyElement& element = header.elements.back();
      PlyProperty property;
      std::string_view type = w.size() > 1 ? w[1] : std::string_view();
      if (w.size() == 5 && w[1] == "list") {
        if (!parse_type(w[2], &property.count_type))
          throw fail("unknown type " + quote_input(w[2]));
        if (!ply_type_is_integer(property.count_type)) {
          throw fail("list count type " + quote_input(w[2]) + " is not an integer type");
        }
        property.is_list = true;
        type = w[3];
      } else if (w.size() != 3) {
        throw fail("expected 'property <type> <name>' or 'property list <type> <type> <name>'");
      }
      if (!parse_type(type, &property.type)) throw fail("unknown type " + quote_input(type));
      property.name = std::string(w.back());
      if (element.find(property.name) >= 0) {
        throw fail("element '" + element.name + "' has property " + quote_input(w.back()) +
                   " twice");
      }
      element.properties.push_back(std::move(property));
    } else {
      throw fail("unknown keyword " + quote_input(w[0]));
    }
  }
  if (!has_format) throw InputError(source, "header has no format line");
  const size_t pos = header.data_offset;

  // Sizes are checked before any caller allocates from them. The bounds are lower bounds (lists
  // counted empty), so an honest file always passes and rows with fixed layout are exact.
  const uint64_t remaining = bytes.size() - pos;
  if (header.format == PlyFormat::kAscii) {
    // Every ASCII value takes at least one character and one separator (the last may omit it).
    uint64_t values_left = (remaining + 1) / 2;
    for (const auto& e : header.elements) {
      const uint64_t per_row = std::max<uint64_t>(e.properties.size(), 1);
      if (e.count > values_left / per_row) {
        throw InputError(source, "file is too short: element '" + e.name + "' declares " +
                                     std::to_string(e.count) + " rows of " +
                                     std::to_string(per_row) + " values but only " +
                                     std::to_string(remaining) + " bytes follow the header");
      }
      values_left -= e.count * per_row;
    }
  } else {
    uint64_t bytes_left = remaining;
    for (const auto& e : header.elements) {
      const uint64_t row = std::max<uint64_t>(e.min_row_bytes(), 1);
      if (e.count > bytes_left / row) {
        throw InputError(source, "file is too short: element '" + e.name + "' declares " +
                                     std::to_string(e.count) + " rows of at least " +
                                     std::to_string(row) + " bytes but only " +
                                     std::to_string(remaining) + " bytes follow the header");
      }
      bytes_left -= e.count * row;
    }
  }
  return header;
}

PlyReader::PlyReader(const std::string& path) : PlyReader(read_file_bytes(path), path) {}

PlyReader::PlyReader(std::vector<char> bytes, std::string source)
    : bytes_(std::move(bytes)), source_(std::move(source)) {
  header_ = parse_ply_header(std::string_view(bytes_.data(), bytes_.size()), source_);
  starts_.push_back(header_.data_offset);
}

size_t PlyReader::element_index(std::string_view name) const {
  for (size_t i = 0; i < header_.elements.size(); ++i) {
    if (header_.elements[i].name == name) return i;
  }
  throw InputError(source_, "has no element '" + std::string(name) + "'");
}

const PlyElement& PlyReader::element(std::string_view name) const {
  return header_.elements[element_index(name)];
}

size_t PlyReader::element_start(size_t e) {
  while (starts_.size() <= e) {
    const size_t previous = starts_.size() - 1;
    starts_.push_back(walk(previous, {}, nullptr, -1, nullptr, nullptr));
  }
  return starts_[e];
}

void PlyReader::read_scalars(std::string_view element, std::span<const std::string> properties,
                             const ScalarRowFn& fn) {
  const size_t e = element_index(element);
  const PlyElement& el = header_.elements[e];
  std::vector<int> slots(el.properties.size(), -1);
  for (size_t j = 0; j < properties.size(); ++j) {
    const int k = el.find(properties[j]);
    if (k < 0) {
      throw InputError(source_,
                       "element '" + el.name + "' has no property '" + properties[j] + "'");
    }
    if (el.properties[k].is_list) {
      throw InputError(source_, "property '" + properties[j] + "' of element '" + el.name +
                                    "' is a list, expected a scalar");
    }
    SKY_ASSERT(slots[k] < 0);  // each property is requested once
    slots[k] = static_cast<int>(j);
  }
  std::vector<double> values(properties.size());
  walk(e, slots, &values, -1, nullptr, [&](uint64_t row) { fn(row, values.data()); });
}

void PlyReader::read_list(std::string_view element, std::string_view property,
                          const ListRowFn& fn) {
  const size_t e = element_index(element);
  const PlyElement& el = header_.elements[e];
  const int k = el.find(property);
  if (k < 0) {
    throw InputError(source_,
                     "element '" + el.name + "' has no property '" + std::string(property) + "'");
  }
  const PlyProperty& list = el.properties[k];
  if (!list.is_list || !ply_type_is_integer(list.type)) {
    throw InputError(source_, "property '" + list.name + "' of element '" + el.name + "' is " +
                                  (list.is_list ? "a list of " : "a scalar ") +
                                  ply_type_name(list.type) + ", not a list of integers");
  }
  std::vector<int64_t> items;
  walk(e, std::vector<int>(el.properties.size(), -1), nullptr, k, &items,
       [&](uint64_t row) { fn(row, items); });
}

size_t PlyReader::walk(size_t e, const std::vector<int>& slots, std::vector<double>* values,
                       int list_property, std::vector<int64_t>* items,
                       const std::function<void(uint64_t)>& row_done) {
  const PlyElement& el = header_.elements[e];
  const size_t start = element_start(e);

  if (header_.format != PlyFormat::kAscii && !el.has_lists()) {
    // Fixed layout: resolve each wanted property's offset once, then read rows directly.
    struct Column {
      size_t offset;
      PlyType type;
      int slot;
    };
    std::vector<Column> columns;
    size_t row_bytes = 0;
    for (size_t k = 0; k < el.properties.size(); ++k) {
      if (!slots.empty() && slots[k] >= 0) {
        columns.push_back({row_bytes, el.properties[k].type, slots[k]});
      }
      row_bytes += ply_type_size(el.properties[k].type);
    }
    // The header check bounded all elements together by their minimum sizes; an element after a
    // list element can start later than that bound assumed.
    if (row_bytes > 0 && el.count > (bytes_.size() - start) / row_bytes) {
      throw InputError(source_, "file is truncated inside element '" + el.name + "' (" +
                                    std::to_string(el.count) + " rows of " +
                                    std::to_string(row_bytes) + " bytes declared)");
    }
    if (row_done) {
      const bool swap = swap_needed(header_.format);
      const char* row = bytes_.data() + start;
      for (uint64_t r = 0; r < el.count; ++r, row += row_bytes) {
        for (const Column& c : columns) {
          (*values)[c.slot] = load_scalar(row + c.offset, c.type, swap);
        }
        row_done(r);
      }
    }
    return start + el.count * row_bytes;
  }

  Cursor cursor(bytes_, start, header_.format, source_, el);
  for (uint64_t r = 0; r < el.count; ++r) {
    for (size_t k = 0; k < el.properties.size(); ++k) {
      const PlyProperty& p = el.properties[k];
      cursor.at(r, p);
      if (p.is_list) {
        const uint64_t n = cursor.list_count(p);
        if (static_cast<int>(k) == list_property) {
          items->clear();
          for (uint64_t i = 0; i < n; ++i) items->push_back(cursor.integer(p.type));
        } else {
          for (uint64_t i = 0; i < n; ++i) cursor.skip(p.type);
        }
      } else if (!slots.empty() && slots[k] >= 0) {
        (*values)[slots[k]] = cursor.value(p.type);
      } else {
        cursor.skip(p.type);
      }
    }
    if (row_done) row_done(r);
  }
  return cursor.pos();
}

}  // namespace skytopia::scene
