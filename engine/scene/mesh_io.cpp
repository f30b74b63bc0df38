#include "engine/scene/mesh_io.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "engine/core/error.h"
#include "engine/scene/ply_format.h"

namespace skytopia::scene {
namespace {

using core::InputError;

std::string extension_error(const std::string& path) {
  return "unknown extension '" + std::filesystem::path(path).extension().string() +
         "' (expected .obj or .ply)";
}

// Appends the fan triangulation of `polygon`. Returns a vertex that some triangle repeats, or -1;
// on a repeat the mesh may hold part of the polygon, which the caller discards by throwing.
int64_t add_fan(std::span<const int64_t> polygon, CollisionMesh* mesh) {
  for (size_t j = 1; j + 1 < polygon.size(); ++j) {
    const auto a = static_cast<uint32_t>(polygon[0]);
    const auto b = static_cast<uint32_t>(polygon[j]);
    const auto c = static_cast<uint32_t>(polygon[j + 1]);
    if (a == b || a == c) return a;
    if (b == c) return b;
    mesh->triangles.push_back({a, b, c});
  }
  return -1;
}

template <typename T>
bool parse_whole(std::string_view s, T* value) {
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *value);
  return ec == std::errc() && ptr == s.data() + s.size();
}

CollisionMesh read_obj(const std::string& path) {
  const std::vector<char> bytes = read_file_bytes(path);
  const std::string_view text(bytes.data(), bytes.size());
  CollisionMesh mesh;
  std::vector<int64_t> polygon;
  // Positive indices may refer to vertices defined later, so their range is checked at the end.
  int64_t max_index = -1;
  size_t max_index_line = 0;
  size_t line_no = 0;
  for (size_t pos = 0; pos < text.size();) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (const size_t hash = line.find('#'); hash != std::string_view::npos)
      line = line.substr(0, hash);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::vector<std::string_view> w = split_words(line);
    const auto fail = [&](const std::string& problem) {
      return InputError(path, "line " + std::to_string(line_no) + ": " + problem);
    };
    if (w.empty()) continue;

    if (w[0] == "v") {
      if (w.size() < 4) throw fail("'v' needs 3 coordinates");
      Eigen::Vector3f v;
      for (int a = 0; a < 3; ++a) {
        if (!parse_whole(w[1 + a], &v[a])) {
          throw fail("'v' coordinate " + quote_input(w[1 + a]) + " is not a number");
        }
      }
      if (!v.allFinite()) throw fail("vertex is not finite");
      mesh.vertices.push_back(v);
    } else if (w[0] == "f") {
      if (w.size() < 4) {
        throw fail("face has " + std::to_string(w.size() - 1) + " vertices, needs at least 3");
      }
      polygon.clear();
      const auto defined = static_cast<int64_t>(mesh.vertices.size());
      for (size_t j = 1; j < w.size(); ++j) {
        const std::string_view ref = w[j].substr(0, w[j].find('/'));
        int64_t index = 0;
        if (!parse_whole(ref, &index)) {
          throw fail("face vertex " + quote_input(w[j]) + " is not an index");
        }
        if (index == 0) throw fail("vertex index 0 is invalid (OBJ indices start at 1)");
        if (index < 0) {
          if (defined + index < 0) {
            throw fail("relative vertex index " + std::to_string(index) + " is out of range (" +
                       std::to_string(defined) + " vertices defined so far)");
          }
          index += defined;
        } else {
          if (index > std::numeric_limits<uint32_t>::max()) {
            throw fail("vertex index " + std::to_string(index) + " is out of range");
          }
          index -= 1;
          if (index > max_index) {
            max_index = index;
            max_index_line = line_no;
          }
        }
        polygon.push_back(index);
      }
      if (const int64_t repeated = add_fan(polygon, &mesh); repeated >= 0) {
        throw fail("face repeats vertex " + std::to_string(repeated + 1));
      }
    }
  }
  if (max_index >= static_cast<int64_t>(mesh.vertices.size())) {
    throw InputError(path, "line " + std::to_string(max_index_line) + ": vertex index " +
                               std::to_string(max_index + 1) + " is out of range (the file has " +
                               std::to_string(mesh.vertices.size()) + " vertices)");
  }
  return mesh;
}

CollisionMesh read_ply_mesh(const std::string& path) {
  PlyReader ply(path);
  const PlyElement& vertex = ply.element("vertex");
  const PlyElement& face = ply.element("face");
  const std::string list_name =
      face.find("vertex_indices") >= 0 ? "vertex_indices" : "vertex_index";
  if (face.find(list_name) < 0) {
    throw InputError(path, "element 'face' has no property 'vertex_indices' or 'vertex_index'");
  }
  CollisionMesh mesh;
  // Both counts were checked against the file's size by the header parser.
  mesh.vertices.reserve(vertex.count);
  mesh.triangles.reserve(face.count);
  const std::vector<std::string> xyz = {"x", "y", "z"};
  ply.read_scalars("vertex", xyz, [&](uint64_t, const double* v) {
    mesh.vertices.push_back(Eigen::Vector3d(v[0], v[1], v[2]).cast<float>());
  });
  const auto n = static_cast<int64_t>(mesh.vertices.size());
  ply.read_list("face", list_name, [&](uint64_t row, std::span<const int64_t> items) {
    const auto fail = [&](const std::string& problem) {
      return InputError(path, "face " + std::to_string(row) + " " + problem);
    };
    if (items.size() < 3) {
      throw fail("has " + std::to_string(items.size()) + " vertices, needs at least 3");
    }
    for (const int64_t k : items) {
      if (k < 0 || k >= n) {
        throw fail("uses vertex " + std::to_string(k) + " but the file has " + std::to_string(n));
      }
    }
    if (const int64_t repeated = add_fan(items, &mesh); repeated >= 0) {
      throw fail("repeats vertex " + std::to_string(repeated));
    }
  });
  return mesh;
}

void append_number(std::string* out, auto value) {
  char buffer[32];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  SKY_ASSERT(ec == std::errc());
  out->append(buffer, ptr);
}

void write_obj(const CollisionMesh& mesh, const std::string& path) {
  std::string text = "# collision mesh written by skytopia\n";
  for (const auto& v : mesh.vertices) {
    text += "v";
    for (int a = 0; a < 3; ++a) {
      text += ' ';
      append_number(&text, v[a]);  // shortest text that reads back to the same float
    }
    text += '\n';
  }
  for (const auto& t : mesh.triangles) {
    text += "f";
    for (const uint32_t k : t) {
      text += ' ';
      append_number(&text, uint64_t{k} + 1);
    }
    text += '\n';
  }
  write_file_bytes(path, text);
}

void write_ply_mesh(const CollisionMesh& mesh, const std::string& path) {
  SKY_DEMAND(mesh.vertices.size() <= static_cast<size_t>(std::numeric_limits<int32_t>::max()));
  const std::string header = "ply\nformat binary_little_endian 1.0\nelement vertex " +
                             std::to_string(mesh.vertices.size()) +
                             "\nproperty float x\nproperty float y\nproperty float z\n"
                             "element face " +
                             std::to_string(mesh.triangles.size()) +
                             "\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<char> bytes(header.begin(), header.end());
  bytes.reserve(bytes.size() + mesh.vertices.size() * 12 + mesh.triangles.size() * 13);
  for (const auto& v : mesh.vertices) {
    for (int a = 0; a < 3; ++a) append_le(&bytes, v[a]);
  }
  for (const auto& t : mesh.triangles) {
    append_le(&bytes, uint8_t{3});
    for (const uint32_t k : t) append_le(&bytes, static_cast<int32_t>(k));
  }
  write_file_bytes(path, bytes);
}

}  // namespace

CollisionMesh read_mesh(const std::string& path) {
  const std::string ext = lower_extension(path);
  CollisionMesh mesh;
  if (ext == ".obj") {
    mesh = read_obj(path);
  } else if (ext == ".ply") {
    mesh = read_ply_mesh(path);
  } else {
    throw InputError(path, extension_error(path));
  }
  mesh.validate(path);
  return mesh;
}

void write_mesh(const CollisionMesh& mesh, const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".obj") {
    write_obj(mesh, path);
  } else if (ext == ".ply") {
    write_ply_mesh(mesh, path);
  } else {
    throw InputError(path, extension_error(path));
  }
}

}  // namespace skytopia::scene
