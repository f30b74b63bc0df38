#include "engine/scene/ply_format.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "engine/core/error.h"
#include "tests/engine/scene/io_test_util.h"

namespace skytopia::scene {
namespace {

using testing::expect_input_error;
using testing::temp_dir;
using testing::write_file;

const std::string kSource = "mem.ply";

// Checks the error policy: an InputError that starts with the input's name, says `fragment`, and is
// one line.
template <typename T>
void put(std::string* out, T value, bool big_endian = false) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (big_endian) std::reverse(bytes, bytes + sizeof(T));
  out->append(bytes, sizeof(T));
}

PlyReader reader(const std::string& bytes) {
  return PlyReader(std::vector<char>(bytes.begin(), bytes.end()), kSource);
}

void expect_bad(const std::string& bytes, const std::string& fragment) {
  expect_input_error([&] { reader(bytes); }, kSource, fragment);
}

// Reads the named scalars of every row, row-major.
std::vector<double> scalars(PlyReader& ply, const std::string& element,
                            const std::vector<std::string>& names) {
  std::vector<double> out;
  ply.read_scalars(element, names,
                   [&](uint64_t, const double* v) { out.insert(out.end(), v, v + names.size()); });
  return out;
}

std::vector<std::vector<int64_t>> lists(PlyReader& ply, const std::string& element,
                                        const std::string& name) {
  std::vector<std::vector<int64_t>> out;
  ply.read_list(element, name, [&](uint64_t row, std::span<const int64_t> items) {
    EXPECT_EQ(row, out.size());
    out.emplace_back(items.begin(), items.end());
  });
  return out;
}

TEST(PlyFormat, ParsesHeaderWithCommentsAliasesAndLists) {
  const std::string text =
      "ply\nformat ascii 1.0\ncomment made by hand\nobj_info anything at all\n"
      "element vertex 1\nproperty int8 a\nproperty uint8 b\nproperty int16 c\nproperty uint16 d\n"
      "property int32 e\nproperty uint32 f\nproperty float32 g\nproperty float64 h\n"
      "property char i\nproperty uchar j\nproperty short k\nproperty ushort l\nproperty int m\n"
      "property uint n\nproperty float o\nproperty double p\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16\n3 0 1 2\n";
  PlyReader ply = reader(text);
  const PlyHeader& h = ply.header();
  EXPECT_EQ(h.format, PlyFormat::kAscii);
  ASSERT_EQ(h.elements.size(), 2u);
  const PlyElement& v = h.elements[0];
  EXPECT_EQ(v.name, "vertex");
  EXPECT_EQ(v.count, 1u);
  const PlyType expected[] = {PlyType::kInt8,    PlyType::kUint8,  PlyType::kInt16,
                              PlyType::kUint16,  PlyType::kInt32,  PlyType::kUint32,
                              PlyType::kFloat32, PlyType::kFloat64};
  ASSERT_EQ(v.properties.size(), 16u);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(v.properties[i].type, expected[i % 8]) << i;
  EXPECT_EQ(v.find("p"), 15);
  EXPECT_EQ(v.find("missing"), -1);
  const PlyProperty& list = h.elements[1].properties[0];
  EXPECT_TRUE(list.is_list);
  EXPECT_EQ(list.count_type, PlyType::kUint8);
  EXPECT_EQ(list.type, PlyType::kInt32);
  EXPECT_EQ(h.data_offset, text.find("1 2 3"));
  EXPECT_EQ(h.find("face"), &h.elements[1]);
  EXPECT_EQ(scalars(ply, "vertex", {"p", "a"}), (std::vector<double>{16, 1}));
  EXPECT_EQ(lists(ply, "face", "vertex_indices"), (std::vector<std::vector<int64_t>>{{0, 1, 2}}));
}

TEST(PlyFormat, ReadsBinaryPropertiesByNameInAnyOrder) {
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
      "property uchar flag\nproperty double y\nproperty int z\nend_header\n";
  for (int r = 0; r < 2; ++r) {
    put(&bytes, 1.5f + r);
    put(&bytes, static_cast<uint8_t>(7 + r));
    put(&bytes, -2.25 - r);
    put(&bytes, static_cast<int32_t>(-40 - r));
  }
  PlyReader ply = reader(bytes);
  EXPECT_EQ(scalars(ply, "vertex", {"z", "x", "y"}),
            (std::vector<double>{-40, 1.5, -2.25, -41, 2.5, -3.25}));
  EXPECT_EQ(scalars(ply, "vertex", {"flag"}), (std::vector<double>{7, 8}));
}

TEST(PlyFormat, DecodesEveryTypeBigEndian) {
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement v 1\nproperty char a\nproperty uchar b\n"
      "property short c\nproperty ushort d\nproperty int e\nproperty uint f\nproperty float g\n"
      "property double h\nend_header\n";
  put(&bytes, int8_t{-5}, true);
  put(&bytes, uint8_t{200}, true);
  put(&bytes, int16_t{-300}, true);
  put(&bytes, uint16_t{60000}, true);
  put(&bytes, int32_t{-70000}, true);
  put(&bytes, uint32_t{3000000000u}, true);
  put(&bytes, 1.5f, true);
  put(&bytes, -2.25, true);
  PlyReader ply = reader(bytes);
  EXPECT_EQ(scalars(ply, "v", {"a", "b", "c", "d", "e", "f", "g", "h"}),
            (std::vector<double>{-5, 200, -300, 60000, -70000, 3e9, 1.5, -2.25}));
}

TEST(PlyFormat, ReadsElementsAfterListsInAnyOrder) {
  // Where "vertex" starts depends on the face lengths, in both encodings.
  const std::string head =
      "element face 2\nproperty list uchar int vertex_indices\n"
      "element vertex 2\nproperty float x\nproperty float y\nend_header\n";
  std::string binary = "ply\nformat binary_little_endian 1.0\n" + head;
  put(&binary, uint8_t{3});
  for (int32_t k : {0, 1, 2}) put(&binary, k);
  put(&binary, uint8_t{4});
  for (int32_t k : {3, 2, 1, 0}) put(&binary, k);
  for (float f : {1.f, 2.f, 3.f, 4.f}) put(&binary, f);
  const std::string ascii = "ply\nformat ascii 1.0\n" + head + "3 0 1 2\n4 3 2 1 0\n1 2\n3 4";
  for (const std::string& bytes : {binary, ascii}) {
    PlyReader ply = reader(bytes);
    EXPECT_EQ(scalars(ply, "vertex", {"y", "x"}), (std::vector<double>{2, 1, 4, 3}));
    EXPECT_EQ(lists(ply, "face", "vertex_indices"),
              (std::vector<std::vector<int64_t>>{{0, 1, 2}, {3, 2, 1, 0}}));
  }
}

TEST(PlyFormat, AcceptsCrlfHeadersAndWhitespaceInAscii) {
  PlyReader ply = reader(
      "ply\r\nformat ascii 1.0\r\nelement vertex 2\r\nproperty float x\r\nend_header\r\n"
      "  +1.25\r\n\t-3e2 ");
  EXPECT_EQ(scalars(ply, "vertex", {"x"}), (std::vector<double>{1.25, -300}));
  // A header that ends the file needs no final newline.
  const std::string bare = "ply\nformat binary_big_endian 1.0\nend_header";
  EXPECT_EQ(reader(bare).header().data_offset, bare.size());
}

TEST(PlyFormat, ReadsFilesFromDisk) {
  const std::string path = temp_dir() + "/a.ply";
  write_file(path, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n7\n");
  PlyReader ply(path);
  EXPECT_EQ(ply.source(), path);
  EXPECT_EQ(scalars(ply, "vertex", {"x"}), (std::vector<double>{7}));
}

TEST(PlyFormat, RejectsMissingAndEmptyFiles) {
  const std::string dir = temp_dir();
  expect_input_error([&] { PlyReader ply(dir + "/missing.ply"); }, dir + "/missing.ply",
                     "cannot be opened");
  write_file(dir + "/empty.ply", "");
  expect_input_error([&] { PlyReader ply(dir + "/empty.ply"); }, dir + "/empty.ply", "empty");
}

TEST(PlyFormat, RejectsMalformedHeaders) {
  const std::string fmt = "ply\nformat ascii 1.0\n";
  expect_bad("PLY\nformat ascii 1.0\nend_header\n", "not a PLY file");
  expect_bad(fmt + "element vertex 1\nproperty float x\n", "no end_header");
  expect_bad(fmt + "element vertex 1\nproperty float x\n1\nend_header\n", "unknown keyword '1'");
  expect_bad(fmt + "element vertex 1\nproperty float x\n" + std::string("\x01\0\x7f\n", 4),
             "no end_header");
  expect_bad(fmt + "element vertex 1\nproperty float x\x01y\nend_header\n1\n",
             "header line 4: has a control character");
  expect_bad("ply\nelement vertex 0\nend_header\n", "no format line");
  expect_bad("ply\nformat binary_middle_endian 1.0\nend_header\n",
             "unknown format 'binary_middle_endian'");
  expect_bad("ply\nformat ascii 2.0\nend_header\n", "version '2.0'");
  expect_bad(fmt + "property float x\nend_header\n", "line 3: property before any element");
  expect_bad(fmt + "element vertex 1\nproperty half x\nend_header\n0\n", "unknown type 'half'");
  expect_bad(fmt + "element f 1\nproperty list float int i\nend_header\n0\n",
             "count type 'float' is not an integer");
  expect_bad(fmt + "element vertex 1\nproperty float x\nproperty float x\nend_header\n0 0\n",
             "property 'x' twice");
  expect_bad(fmt + "element vertex 1\nelement vertex 1\nend_header\n0 0\n",
             "element 'vertex' appears twice");
  expect_bad(fmt + "element vertex -1\nend_header\n", "count '-1'");
  expect_bad(fmt + "element vertex 99999999999999999999\nend_header\n", "below 2^64");
  expect_bad(fmt + "element vertex\nend_header\n", "expected 'element <name> <count>'");
}

TEST(PlyFormat, ChecksCountsAgainstTheFileSizeBeforeReading) {
  const std::string props = "property float x\nproperty float y\nend_header\n";
  std::string two_rows;
  for (int i = 0; i < 4; ++i) put(&two_rows, 1.f);
  const std::string le = "ply\nformat binary_little_endian 1.0\nelement vertex ";
  reader(le + "2\n" + props + two_rows);  // exactly enough
  expect_bad(le + "3\n" + props + two_rows,
             "element 'vertex' declares 3 rows of at least 8 bytes but only 16 bytes follow");
  expect_bad(le + "1099511627776\n" + props + two_rows, "declares 1099511627776 rows");
  expect_bad(le + "18446744073709551615\n" + props + two_rows, "too short");
  // Two elements that each fit but not together.
  expect_bad(le + "2\n" + "property float x\nelement more 1\nproperty float y\nend_header\n" +
                 std::string(8, '\0'),
             "element 'more' declares 1 rows");
  const std::string ascii = "ply\nformat ascii 1.0\nelement vertex ";
  expect_bad(ascii + "1099511627776\n" + props + "1 2\n3 4\n", "too short");
  expect_bad(ascii + "3\n" + props + "1 2\n3 4\n", "declares 3 rows of 2 values");
}

TEST(PlyFormat, RejectsTruncatedAndMalformedData) {
  const std::string le = "ply\nformat binary_little_endian 1.0\n";
  const std::string faces = "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  std::string long_list = le + faces;
  put(&long_list, uint8_t{200});
  for (int32_t k : {0, 1, 2}) put(&long_list, k);
  expect_input_error(
      [&] {
        PlyReader ply = reader(long_list);
        lists(ply, "face", "vertex_indices");
      },
      kSource, "list of 200 items runs past the end of the file");

  std::string negative = le + "element face 1\nproperty list char int vertex_indices\nend_header\n";
  put(&negative, int8_t{-1});
  expect_input_error(
      [&] {
        PlyReader ply = reader(negative);
        lists(ply, "face", "vertex_indices");
      },
      kSource, "negative length -1 (element 'face', row 0, property 'vertex_indices')");

  // An element after a list element can run off the end although the header check passed.
  std::string after = le +
                      "element face 1\nproperty list uchar uchar i\n"
                      "element vertex 1\nproperty uchar x\nend_header\n";
  put(&after, uint8_t{2});
  put(&after, uint8_t{5});
  put(&after, uint8_t{9});
  expect_input_error(
      [&] {
        PlyReader ply = reader(after);
        scalars(ply, "vertex", {"x"});
      },
      kSource, "truncated inside element 'vertex'");

  const std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nend_header\n";
  expect_input_error(
      [&] {
        PlyReader ply = reader(ascii + "1 2\n3 4\n5      ");
        scalars(ply, "vertex", {"x"});
      },
      kSource, "file is truncated (element 'vertex', row 2, property 'y')");
  expect_input_error(
      [&] {
        PlyReader ply = reader(ascii + "1 2\n3 abc\n5 6\n");
        scalars(ply, "vertex", {"x"});
      },
      kSource, "expected a number, found 'abc' (element 'vertex', row 1, property 'y')");
  expect_input_error(
      [&] {
        PlyReader ply = reader("ply\nformat ascii 1.0\n" + faces + "3 0 1.5 2\n");
        lists(ply, "face", "vertex_indices");
      },
      kSource, "expected an integer");
}

TEST(PlyFormat, RejectsMissingElementsAndWrongPropertyKinds) {
  PlyReader ply = reader(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty list uchar float l\n"
      "end_header\n1 0\n");
  expect_input_error([&] { ply.element("face"); }, kSource, "has no element 'face'");
  expect_input_error(
      [&] {
        scalars(ply, "vertex", {"x", "q"});
      },
      kSource, "element 'vertex' has no property 'q'");
  expect_input_error([&] { scalars(ply, "vertex", {"l"}); }, kSource, "is a list");
  expect_input_error([&] { lists(ply, "vertex", "x"); }, kSource, "not a list of integers");
  expect_input_error([&] { lists(ply, "vertex", "l"); }, kSource, "not a list of integers");
}

TEST(PlyFormat, FileHelpersRoundTripAndLowerExtensions) {
  const std::string path = temp_dir() + "/bytes.bin";
  const std::string data("a\0b", 3);
  write_file_bytes(path, data);
  const std::vector<char> back = read_file_bytes(path);
  EXPECT_EQ(std::string(back.begin(), back.end()), data);
  expect_input_error([&] { write_file_bytes(temp_dir() + "/no/such/dir.ply", data); },
                     temp_dir() + "/no/such/dir.ply", "cannot be written");
  EXPECT_EQ(lower_extension("/a/b.PlY"), ".ply");
  EXPECT_EQ(lower_extension("/a.d/b"), "");
}

}  // namespace
}  // namespace skytopia::scene
