#include "engine/scene/mesh_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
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

using Triangles = std::vector<CollisionMesh::Triangle>;

template <typename T>
void put(std::string* out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out->append(bytes, sizeof(T));
}

// A unit square in z = 0 and a point above it: 5 vertices.
const std::string kObjVertices =
    "v 0 0 0\nv 1 0 0 1.0\nv 1 1 0 0.5 0.5 0.5\nv 0 1 0\nv 0.5 0.5 2\n";

TEST(MeshIo, ReadsObjFaceFormsAndIgnoresOtherLines) {
  const std::string path = temp_dir() + "/m.obj";
  write_file(path,
             "# a comment\nmtllib m.mtl\no thing\ng group\ns 1\nusemtl stone\n" + kObjVertices +
                 "vn 0 0 1\nvt 0.5 0.5\n"
                 "f 1 2 5\n"
                 "f 2/1 3/1 5/1\n"
                 "f 3//1 4//1 5//1   # trailing comment\r\n"
                 "f 4/1/1 1/1/1 5/1/1\n"
                 "f -5 -2 -3 -4\n");  // the square, relative, as a fan
  const CollisionMesh mesh = read_mesh(path);
  ASSERT_EQ(mesh.vertices.size(), 5u);
  EXPECT_EQ(mesh.vertices[2], Eigen::Vector3f(1, 1, 0));
  EXPECT_EQ(mesh.triangles,
            (Triangles{{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}, {0, 3, 2}, {0, 2, 1}}));
}

TEST(MeshIo, ObjErrorsCarryTheLineNumber) {
  const std::string dir = temp_dir();
  const auto check = [&](const std::string& file, const std::string& text,
                         const std::string& fragment) {
    const std::string path = dir + "/" + file;
    write_file(path, text);
    expect_input_error([&] { read_mesh(path); }, path, fragment);
  };
  check("short_v.obj", "v 0 0 0\nv 1 2\n", "line 2: 'v' needs 3 coordinates");
  check("bad_v.obj", "v 0 0 0\n\nv 1 x 2\n", "line 3: 'v' coordinate 'x' is not a number");
  check("nan_v.obj", "v 0 nan 0\n", "line 1: vertex is not finite");
  check("two.obj", kObjVertices + "f 1 2\n", "line 6: face has 2 vertices, needs at least 3");
  check("zero.obj", kObjVertices + "f 0 1 2\n", "line 6: vertex index 0 is invalid");
  check("word.obj", kObjVertices + "f 1 two 3\n", "line 6: face vertex 'two' is not an index");
  check("range.obj", kObjVertices + "f 1 2 3\nf 1 2 6\nf 1 2 3\n",
        "line 7: vertex index 6 is out of range (the file has 5 vertices)");
  check("neg_range.obj", kObjVertices + "f -1 -2 -6\n",
        "line 6: relative vertex index -6 is out of range (5 vertices defined so far)");
  check("repeat.obj", kObjVertices + "f 1 2 3\nf 1 2 2\n", "line 7: face repeats vertex 2");
  check("none.obj", "v 0 0 0\n", "mesh has no triangles");
  check("empty.obj", "", "empty");
}

// The OBJ test's five vertices, with an extra per-vertex property.
std::string ascii_ply(const std::string& faces, int face_count,
                      const std::string& vertices =
                          "0 0 0 255\n1 0 0 0\n1 1 0 0\n0 1 0 0\n"
                          "0.5 0.5 2 0\n") {
  return "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
         "property float z\nproperty uchar red\nelement face " +
         std::to_string(face_count) + "\nproperty list uchar int vertex_indices\nend_header\n" +
         vertices + faces;
}

TEST(MeshIo, ReadsAsciiPlyWithPolygons) {
  const std::string path = temp_dir() + "/m.ply";
  write_file(path, ascii_ply("3 0 1 4\n4 0 3 2 1\n", 2));
  const CollisionMesh mesh = read_mesh(path);
  ASSERT_EQ(mesh.vertices.size(), 5u);
  EXPECT_EQ(mesh.vertices[4], Eigen::Vector3f(0.5f, 0.5f, 2));
  EXPECT_EQ(mesh.triangles, (Triangles{{0, 1, 4}, {0, 3, 2}, {0, 2, 1}}));
}

TEST(MeshIo, ReadsBinaryPlyWithDoublesAndVertexIndex) {
  // Faces first, doubles, an extra per-face property and `vertex_index` with ushort items.
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement face 2\nproperty uchar flags\n"
      "property list uint ushort vertex_index\nelement vertex 4\nproperty double z\n"
      "property double y\nproperty double x\nend_header\n";
  put(&bytes, uint8_t{9});
  put(&bytes, uint32_t{3});
  for (uint16_t k : {0, 1, 2}) put(&bytes, k);
  put(&bytes, uint8_t{9});
  put(&bytes, uint32_t{3});
  for (uint16_t k : {0, 2, 3}) put(&bytes, k);
  for (int i = 0; i < 4; ++i) {
    put(&bytes, 0.0);
    put(&bytes, i >= 2 ? 1.0 : 0.0);
    put(&bytes, i == 1 || i == 2 ? 1.0 : 0.0);
  }
  const std::string path = temp_dir() + "/m.PLY";
  write_file(path, bytes);
  const CollisionMesh mesh = read_mesh(path);
  ASSERT_EQ(mesh.vertices.size(), 4u);
  EXPECT_EQ(mesh.vertices[2], Eigen::Vector3f(1, 1, 0));
  EXPECT_EQ(mesh.triangles, (Triangles{{0, 1, 2}, {0, 2, 3}}));
  EXPECT_DOUBLE_EQ(mesh.area(), 1.0);
}

TEST(MeshIo, RejectsBadPlyMeshes) {
  const std::string dir = temp_dir();
  const auto check = [&](const std::string& file, const std::string& text,
                         const std::string& fragment) {
    const std::string path = dir + "/" + file;
    write_file(path, text);
    expect_input_error([&] { read_mesh(path); }, path, fragment);
  };
  check("range.ply", ascii_ply("3 0 1 2\n3 0 1 5\n", 2), "face 1 uses vertex 5 but the file has 5");
  check("negative.ply", ascii_ply("3 0 -1 2\n", 1), "face 0 uses vertex -1 but the file has 5");
  check("repeat.ply", ascii_ply("3 0 1 2\n4 0 1 1 2\n", 2), "face 1 repeats vertex 1");
  check("two.ply", ascii_ply("2 0 1\n", 1), "face 0 has 2 vertices, needs at least 3");
  check("inf.ply", ascii_ply("3 0 1 2\n", 1, "0 0 0 0\n1 0 0 0\n1 1 0 0\n0 1 0 0\n0 inf 2 0\n"),
        "vertex 4 is not finite");
  check("no_faces.ply",
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
        "property float y\nproperty float z\nend_header\n0 0 0\n",
        "has no element 'face'");
  check("no_list.ply",
        "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
        "element face 0\nproperty list uchar int corners\nend_header\n",
        "no property 'vertex_indices' or 'vertex_index'");
  check("float_list.ply",
        "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
        "property float y\nproperty float z\nelement face 0\n"
        "property list uchar float vertex_indices\nend_header\n",
        "not a list of integers");
  check("huge.ply",
        "ply\nformat binary_little_endian 1.0\nelement vertex 1099511627776\n"
        "property float x\nproperty float y\nproperty float z\nend_header\n",
        "declares 1099511627776 rows");
  check("no_end.ply", "ply\nformat ascii 1.0\nelement vertex 1\n", "no end_header");
}

TEST(MeshIo, RejectsUnknownExtensionsAndMissingFiles) {
  const std::string dir = temp_dir();
  expect_input_error([&] { read_mesh(dir + "/m.stl"); }, dir + "/m.stl",
                     "unknown extension '.stl' (expected .obj or .ply)");
  expect_input_error([&] { read_mesh(dir + "/missing.obj"); }, dir + "/missing.obj",
                     "cannot be opened");
  expect_input_error([&] { read_mesh(dir + "/missing.ply"); }, dir + "/missing.ply",
                     "cannot be opened");
  expect_input_error([&] { write_mesh(CollisionMesh{}, dir + "/m.stl"); }, dir + "/m.stl",
                     "unknown extension '.stl'");
}

CollisionMesh tetrahedron() {
  CollisionMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1.f / 3, 0, 0}, {0, 1e-7f, 0}, {0, 0, -123456.7f}};
  mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  return mesh;
}

TEST(MeshIo, WriteThenReadRoundTripsExactly) {
  const std::string dir = temp_dir();
  const CollisionMesh mesh = tetrahedron();
  for (const char* name : {"/t.ply", "/t.obj", "/T.OBJ"}) {
    SCOPED_TRACE(name);
    write_mesh(mesh, dir + name);
    const CollisionMesh back = read_mesh(dir + name);
    EXPECT_EQ(back.vertices, mesh.vertices);
    EXPECT_EQ(back.triangles, mesh.triangles);
  }
  std::ifstream in(dir + "/t.ply", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(bytes.find("element face 4\nproperty list uchar int vertex_indices\nend_header\n"),
            std::string::npos);
}

}  // namespace
}  // namespace skytopia::scene
