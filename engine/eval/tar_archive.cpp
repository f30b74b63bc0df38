#include "engine/eval/tar_archive.h"

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "engine/core/error.h"

namespace skytopia::eval {

namespace {

constexpr size_t kBlock = 512;
using Header = std::array<char, kBlock>;

// An octal field of `width` bytes: digits, then a NUL.
void put_octal(char* field, size_t width, uint64_t value) {
  std::snprintf(field, width, "%0*llo", static_cast<int>(width - 1),
                static_cast<unsigned long long>(value));
}

uint64_t header_checksum(const Header& h) {
  uint64_t sum = 0;
  for (size_t i = 0; i < kBlock; ++i)
    sum += (i >= 148 && i < 156) ? ' ' : static_cast<unsigned char>(h[i]);
  return sum;
}

uint64_t parse_octal(const char* field, size_t width, const std::string& path) {
  uint64_t v = 0;
  size_t i = 0;
  while (i < width && field[i] == ' ') ++i;
  for (; i < width && field[i] >= '0' && field[i] <= '7'; ++i) v = v * 8 + (field[i] - '0');
  if (i < width && field[i] != '\0' && field[i] != ' ')
    throw core::InputError(path, "a tar header has a malformed number");
  return v;
}

uint64_t padded(uint64_t size) { return (size + kBlock - 1) / kBlock * kBlock; }

}  // namespace

TarWriter::TarWriter(std::string path) : path_(std::move(path)) {
  out_.open(path_, std::ios::binary | std::ios::trunc);
  if (!out_) throw core::InputError(path_, "cannot write");
}

uint64_t TarWriter::add(std::string_view name, std::string_view data) {
  if (name.empty() || name.size() > 100)
    throw core::InputError(path_,
                           "tar member name '" + std::string(name) + "' must have 1 to 100 bytes");
  Header h{};
  std::memcpy(h.data(), name.data(), name.size());
  put_octal(&h[100], 8, 0644);
  put_octal(&h[108], 8, 0);
  put_octal(&h[116], 8, 0);
  put_octal(&h[124], 12, data.size());
  put_octal(&h[136], 12, 0);
  h[156] = '0';
  std::memcpy(&h[257], "ustar", 6);
  std::memcpy(&h[263], "00", 2);
  char sum[8];
  std::snprintf(sum, sizeof sum, "%06llo", static_cast<unsigned long long>(header_checksum(h)));
  std::memcpy(&h[148], sum, 7);
  h[155] = ' ';
  out_.write(h.data(), kBlock);
  const uint64_t at = offset_ + kBlock;
  out_.write(data.data(), static_cast<std::streamsize>(data.size()));
  const Header zeros{};
  out_.write(zeros.data(), static_cast<std::streamsize>(padded(data.size()) - data.size()));
  if (!out_) throw core::InputError(path_, "writing failed");
  offset_ = at + padded(data.size());
  return at;
}

void TarWriter::close() {
  const Header zeros{};
  out_.write(zeros.data(), kBlock);
  out_.write(zeros.data(), kBlock);
  out_.close();
  if (!out_) throw core::InputError(path_, "writing failed");
  offset_ += 2 * kBlock;
}

std::vector<TarMember> list_tar(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError(path, "cannot open");
  const uint64_t file_size = std::filesystem::file_size(path);
  std::vector<TarMember> out;
  uint64_t at = 0;
  while (at + kBlock <= file_size) {
    Header h{};
    in.seekg(static_cast<std::streamoff>(at));
    in.read(h.data(), kBlock);
    if (!in) throw core::InputError(path, "cannot read a tar header");
    if (h[0] == '\0') return out;  // the end-of-archive blocks
    if (parse_octal(&h[148], 8, path) != header_checksum(h))
      throw core::InputError(path, "a tar header's checksum is wrong at byte " +
                                       std::to_string(at) + " (the file is damaged)");
    TarMember m;
    m.name.assign(h.data(), strnlen(h.data(), 100));
    m.size = parse_octal(&h[124], 12, path);
    m.offset = at + kBlock;
    if (m.offset + m.size > file_size)
      throw core::InputError(path, "member '" + m.name + "' runs past the end (truncated)");
    const char type = h[156];
    if (type == '0' || type == '\0') out.push_back(m);
    at = m.offset + padded(m.size);
  }
  throw core::InputError(path, "has no end-of-archive blocks (truncated)");
}

std::string read_member(const std::string& path, const TarMember& m) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError(path, "cannot open");
  std::string data(m.size, '\0');
  in.seekg(static_cast<std::streamoff>(m.offset));
  in.read(data.data(), static_cast<std::streamsize>(m.size));
  if (!in) throw core::InputError(path, "cannot read member '" + m.name + "'");
  return data;
}

}  // namespace skytopia::eval
