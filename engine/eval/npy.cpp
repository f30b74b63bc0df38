#include "engine/eval/npy.h"

#include <cstring>
#include <regex>

#include "engine/core/error.h"

namespace skytopia::eval {

namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;

size_t element_size(NpyType t) { return t == kFloat32 ? 4 : 1; }
const char* descr(NpyType t) { return t == kFloat32 ? "<f4" : "|u1"; }

int64_t product(const std::vector<int64_t>& shape) {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

}  // namespace

int64_t NpyArray::count() const { return product(shape); }

std::string npy_bytes(NpyType type, const std::vector<int64_t>& shape, const void* data) {
  std::string dims;
  for (int64_t d : shape) dims += std::to_string(d) + ",";
  if (shape.size() > 1) dims.pop_back();  // (5,) for one dimension, (5,3) otherwise
  std::string header = std::string("{'descr': '") + descr(type) +
                       "', 'fortran_order': False, 'shape': (" + dims + "), }";
  // Magic, version, a 2-byte length, then the header padded with spaces to a multiple of 64.
  const size_t before = kMagicSize + 2 + 2;
  header.append((64 - (before + header.size() + 1) % 64) % 64, ' ');
  header += '\n';
  std::string out(kMagic, kMagicSize);
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(header.size() & 0xFF);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  out.append(static_cast<const char*>(data),
             static_cast<size_t>(product(shape)) * element_size(type));
  return out;
}

NpyHeader parse_npy_header(std::string_view bytes, uint64_t total, const std::string& source) {
  const auto bad = [&](const std::string& why) { return core::InputError(source, why); };
  if (bytes.size() < 10 || bytes.substr(0, kMagicSize) != std::string_view(kMagic, kMagicSize))
    throw bad("is not a .npy array");
  if (bytes[6] != 1) throw bad("is a .npy of version " + std::to_string(bytes[6]) + ", not 1");
  const size_t length = static_cast<unsigned char>(bytes[8]) |
                        (static_cast<size_t>(static_cast<unsigned char>(bytes[9])) << 8);
  if (10 + length > bytes.size()) throw bad("has a truncated .npy header");
  const std::string header(bytes.substr(10, length));
  static const std::regex form(
      R"(\{'descr': '([<|]?[a-z0-9]+)', 'fortran_order': False, 'shape': \(([0-9, ]*)\), *\}\s*)");
  std::smatch m;
  if (!std::regex_match(header, m, form)) throw bad("has a .npy header this reader does not know");
  NpyHeader h;
  if (m[1] == "<f4") {
    h.type = kFloat32;
  } else if (m[1] == "|u1" || m[1] == "u1") {
    h.type = kUint8;
  } else {
    throw bad("holds " + m[1].str() + " elements; shards hold only <f4 and |u1");
  }
  const std::string dims = m[2];
  for (size_t at = 0; at < dims.size();) {
    const size_t end = dims.find(',', at);
    const std::string d = dims.substr(at, end == std::string::npos ? std::string::npos : end - at);
    if (d.find_first_not_of(' ') != std::string::npos) h.shape.push_back(std::stoll(d));
    if (end == std::string::npos) break;
    at = end + 1;
  }
  h.data_offset = 10 + length;
  const uint64_t need = static_cast<uint64_t>(product(h.shape)) * element_size(h.type);
  if (total != h.data_offset + need)
    throw bad("has " + std::to_string(total - h.data_offset) +
              " bytes of elements where its shape needs " + std::to_string(need));
  return h;
}

NpyArray parse_npy(std::string_view bytes, const std::string& source) {
  const NpyHeader h = parse_npy_header(bytes, bytes.size(), source);
  NpyArray a;
  a.type = h.type;
  a.shape = h.shape;
  a.data = bytes.substr(h.data_offset);
  return a;
}

}  // namespace skytopia::eval
