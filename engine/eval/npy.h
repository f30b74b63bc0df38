// NumPy's .npy format (version 1.0) for the arrays inside demonstration shards, so that
// `np.load(io.BytesIO(member))` reads them with nothing but numpy.
//
//   std::string b = eval::npy_bytes(eval::kFloat32, {rows, cols}, values.data());
//   eval::NpyArray a = eval::parse_npy(b, "shard.tar:indoor-01/r0/0003.steps.npy");
//   a.shape == {rows, cols};  const float* v = a.as<float>();
//
// Only little-endian float32 ("<f4") and uint8 ("|u1") in C order are written or read: the two
// types the shards hold. Anything else is a core::InputError naming the source.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace skytopia::eval {

enum class NpyType { kFloat32, kUint8 };
inline constexpr NpyType kFloat32 = NpyType::kFloat32;
inline constexpr NpyType kUint8 = NpyType::kUint8;

/// The .npy file of an array of `shape` whose elements start at `data`.
std::string npy_bytes(NpyType type, const std::vector<int64_t>& shape, const void* data);

struct NpyArray {
  NpyType type = kUint8;
  std::vector<int64_t> shape;
  std::string_view data;  ///< the elements, into the parsed bytes
  int64_t count() const;
  template <typename T>
  const T* as() const {
    return reinterpret_cast<const T*>(data.data());
  }
};
/// Parses `bytes` (which must outlive the result). `source` names it in errors.
NpyArray parse_npy(std::string_view bytes, const std::string& source);

/// The header alone, from the first bytes of a .npy of `total` bytes (at least the whole header:
/// 512 bytes always are): its type, shape and where the elements start. For arrays that are
/// mapped rather than read.
struct NpyHeader {
  NpyType type = kUint8;
  std::vector<int64_t> shape;
  size_t data_offset = 0;
};
NpyHeader parse_npy_header(std::string_view head, uint64_t total, const std::string& source);

}  // namespace skytopia::eval
