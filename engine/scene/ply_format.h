// PLY files: the header parser and element reader shared by the Gaussian and mesh loaders.
//
//   scene::PlyReader ply("capture.ply");               // reads the file once, checks the header
//   const std::vector<std::string> names = {"x", "y", "z"};
//   ply.read_scalars("vertex", names, [&](uint64_t row, const double* xyz) { ... });
//   ply.read_list("face", "vertex_indices", [&](uint64_t row, std::span<const int64_t> f) {});
//
// Properties are found by name, so files with extra, missing or reordered properties read the same.
// The header is untrusted: every element count is checked against the bytes that follow the header
// before anything is sized from it, so a header claiming 2^40 vertices is an InputError.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/scene/file_io.h"

namespace skytopia::scene {

/// Appends `value` to `out` in little-endian byte order (binary_little_endian PLY, .splat).
template <typename T>
void append_le(std::vector<char>* out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) {
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  }
  out->insert(out->end(), bytes, bytes + sizeof(T));
}

enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

enum class PlyType : uint8_t {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kFloat32,
  kFloat64
};

/// Bytes per value in a binary file.
int ply_type_size(PlyType type);
/// True for the integer types (every type but float and double).
bool ply_type_is_integer(PlyType type);
/// The name the header uses for `type` ("char", "uchar", ..., "double").
const char* ply_type_name(PlyType type);

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  ///< value type; for a list, the type of each item
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;  ///< list only: the type of the leading item count
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;

  /// Index of the property called `name`, or -1.
  int find(std::string_view property) const;
  /// Fewest bytes one row can take in a binary file (lists counted as empty).
  uint64_t min_row_bytes() const;
  bool has_lists() const;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  size_t data_offset = 0;  ///< first byte after the end_header line

  /// The element called `name`, or nullptr.
  const PlyElement* find(std::string_view element) const;
};

/// Parses the header at the start of `bytes` and checks every element count against the bytes after
/// it. `source` names the input in errors. Throws core::InputError.
PlyHeader parse_ply_header(std::string_view bytes, const std::string& source);

/// Reads the elements of one PLY file held in memory. Elements may be read in any order.
class PlyReader {
 public:
  /// Called once per row with the requested scalars, in the order they were requested.
  using ScalarRowFn = std::function<void(uint64_t row, const double* values)>;
  /// Called once per row with the items of the requested list.
  using ListRowFn = std::function<void(uint64_t row, std::span<const int64_t> items)>;

  /// Reads `path` whole and parses its header. Throws core::InputError.
  explicit PlyReader(const std::string& path);
  /// Parses bytes already in memory; `source` names them in errors. Throws core::InputError.
  PlyReader(std::vector<char> bytes, std::string source);

  const PlyHeader& header() const { return header_; }
  const std::string& source() const { return source_; }
  /// The element called `name`. Throws core::InputError when the file has none.
  const PlyElement& element(std::string_view name) const;

  /// Visits every row of `element`, converting the scalar properties named in `properties` to
  /// double. Throws core::InputError when one is missing or is a list, or the data is malformed.
  void read_scalars(std::string_view element, std::span<const std::string> properties,
                    const ScalarRowFn& fn);
  /// Visits every row of `element`, giving the items of its list property `property`, which must
  /// hold an integer type. Throws core::InputError as read_scalars does.
  void read_list(std::string_view element, std::string_view property, const ListRowFn& fn);

 private:
  size_t element_index(std::string_view name) const;
  // Byte offset where element `e` starts; elements before it are skipped (and checked) once.
  size_t element_start(size_t e);
  // Walks every row of element `e`. Scalars whose slot in `slots` (one per property, or empty to
  // skip them all) is >= 0 go to `values`; the list at index `list_property` goes to `items`;
  // `row_done` runs after each row. Returns the offset just past the element.
  size_t walk(size_t e, const std::vector<int>& slots, std::vector<double>* values,
              int list_property, std::vector<int64_t>* items,
              const std::function<void(uint64_t)>& row_done);

  std::vector<char> bytes_;
  std::string source_;
  PlyHeader header_;
  std::vector<size_t> starts_;  // known element start offsets, a prefix of header_.elements
};

}  // namespace skytopia::scene
