// Uncompressed POSIX ustar archives: the container of demonstration shards (WebDataset's
// convention), readable by Python's tarfile and GNU tar.
//
//   eval::TarWriter tar("shards/000000.tar.tmp");
//   tar.add("indoor-01/r0/0003.json", text);       // one member, padded to 512-byte blocks
//   tar.close();                                    // the two zero blocks that end an archive
//   for (const eval::TarMember& m : eval::list_tar("shards/000000.tar"))
//     std::string bytes = eval::read_member("shards/000000.tar", m);
//
// Only regular files are written, with mode 0644 and mtime 0, so the same members give the same
// bytes. list_tar checks every header's checksum and that each member lies inside the file, and
// names the file in its core::InputError otherwise.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace skytopia::eval {

struct TarMember {
  std::string name;
  uint64_t offset = 0;  ///< of the member's data in the archive, bytes
  uint64_t size = 0;    ///< bytes
};

class TarWriter {
 public:
  /// Creates (truncates) `path`. Throws core::InputError naming it when it cannot be written.
  explicit TarWriter(std::string path);
  /// Appends a member; `name` has at most 100 bytes. Returns where its data starts.
  uint64_t add(std::string_view name, std::string_view data);
  /// Writes the end of archive and closes the file; checks that everything reached the disk.
  void close();
  uint64_t bytes() const { return offset_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ofstream out_;
  uint64_t offset_ = 0;
};

/// The members of the archive at `path`, in order.
std::vector<TarMember> list_tar(const std::string& path);
/// The data of member `m` of the archive at `path`.
std::string read_member(const std::string& path, const TarMember& m);

}  // namespace skytopia::eval
