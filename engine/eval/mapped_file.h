// A whole file mapped read-only into memory: training reads shard frames through it, so a dataset
// larger than memory streams from disk through the page cache instead of being loaded.
//
//   auto shard = std::make_shared<eval::MappedFile>("data/train/shards/000000.tar");
//   const uint8_t* frame = shard->data() + views.offset + t * frame_bytes;
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace skytopia::eval {

class MappedFile {
 public:
  /// Throws core::InputError naming `path` when it cannot be opened or mapped.
  explicit MappedFile(std::string path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  const uint8_t* data() const { return data_; }
  size_t size() const { return size_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace skytopia::eval
