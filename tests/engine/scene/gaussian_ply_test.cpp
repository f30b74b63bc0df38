#include "engine/scene/gaussian_ply.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>

#include "engine/core/error.h"
#include "engine/scene/ply_format.h"
#include "tests/engine/scene/io_test_util.h"

namespace skytopia::scene {
namespace {

using testing::expect_activated;
using testing::expect_input_error;
using testing::temp_dir;
using testing::write_file;

struct Column {
  std::string type;  // "float", "double" or "uchar"
  std::string name;
};

// A PLY with one vertex element, one value per column per row, in any of the three encodings.
std::string vertex_ply(const std::string& format, const std::vector<Column>& columns,
                       const std::vector<std::vector<double>>& rows, int64_t declared = -1) {
  std::string out =
      "ply\nformat " + format + " 1.0\ncomment crafted by gaussian_ply_test\n" + "element vertex " +
      std::to_string(declared >= 0 ? declared : static_cast<int64_t>(rows.size())) + "\n";
  for (const auto& c : columns) out += "property " + c.type + " " + c.name + "\n";
  out += "end_header\n";
  const bool big = format == "binary_big_endian";
  const auto put = [&](const auto value) {
    char bytes[sizeof(value)];
    std::memcpy(bytes, &value, sizeof(value));
    if (big) std::reverse(bytes, bytes + sizeof(value));
    out.append(bytes, sizeof(value));
  };
  for (const auto& row : rows) {
    std::ostringstream line;
    line.precision(17);
    for (size_t j = 0; j < columns.size(); ++j) {
      if (format == "ascii") {
        line << (j ? " " : "") << row[j];
      } else if (columns[j].type == "double") {
        put(row[j]);
      } else if (columns[j].type == "uchar") {
        put(static_cast<uint8_t>(row[j]));
      } else {
        put(static_cast<float>(row[j]));
      }
    }
    if (format == "ascii") out += line.str() + "\n";
  }
  return out;
}

std::vector<std::string> inria_names(int degree, bool normals) {
  std::vector<std::string> names = {"x", "y", "z"};
  if (normals) names.insert(names.end(), {"nx", "ny", "nz"});
  names.insert(names.end(), {"f_dc_0", "f_dc_1", "f_dc_2"});
  for (int j = 0; j < 3 * ((degree + 1) * (degree + 1) - 1); ++j) {
    names.push_back("f_rest_" + std::to_string(j));
  }
  names.insert(names.end(),
               {"opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"});
  return names;
}

std::vector<Column> float_columns(const std::vector<std::string>& names) {
  std::vector<Column> columns;
  for (const auto& n : names) columns.push_back({"float", n});
  return columns;
}

double logit(double p) { return std::log(p / (1.0 - p)); }

// The stored value of `name` for Gaussian i: every value distinct, so a misplaced one shows.
double stored(const std::string& name, int i) {
  if (name == "x") return i + 0.1;
  if (name == "y") return i + 0.2;
  if (name == "z") return i + 0.3;
  if (name.starts_with("f_dc_")) return i + 0.01 * (1 + std::stoi(name.substr(5)));
  if (name.starts_with("f_rest_")) return 100 + std::stoi(name.substr(7)) + 1000 * i;
  if (name == "opacity") return logit(0.2 + 0.1 * i);
  if (name.starts_with("scale_")) return std::log(0.1 * (1 + std::stoi(name.substr(6))) + i);
  if (name == "rot_0") return 4.0 * (i + 1);  // w
  if (name == "rot_2") return 3.0 * (i + 1);  // y
  return 0.0;                                 // normals, rot_1, rot_3, unknown extras
}

std::vector<std::vector<double>> rows_for(const std::vector<Column>& columns, int n) {
  std::vector<std::vector<double>> rows(n);
  for (int i = 0; i < n; ++i) {
    for (const auto& c : columns) rows[i].push_back(stored(c.name, i));
  }
  return rows;
}

// Checks the activated values of Gaussians made by stored().
void expect_activated(const GaussianCloud& cloud, int n, int degree) {
  ASSERT_EQ(cloud.size(), static_cast<size_t>(n));
  ASSERT_EQ(cloud.sh_degree, degree);
  ASSERT_TRUE(cloud.consistent());
  const int k_count = (degree + 1) * (degree + 1);
  for (int i = 0; i < n; ++i) {
    SCOPED_TRACE("gaussian " + std::to_string(i));
    EXPECT_TRUE(cloud.positions[i].isApprox(Eigen::Vector3f(i + 0.1f, i + 0.2f, i + 0.3f)));
    EXPECT_NEAR(cloud.opacities[i], 0.2 + 0.1 * i, 1e-6);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(cloud.scales[i][a], 0.1 * (a + 1) + i, 1e-5);
    EXPECT_TRUE(cloud.rotations[i].isApprox(Eigen::Vector4f(0.8f, 0.f, 0.6f, 0.f)));
    const float* sh = cloud.sh_of(i);
    for (int c = 0; c < 3; ++c) {
      EXPECT_FLOAT_EQ(sh[c], static_cast<float>(i + 0.01 * (c + 1)));
      for (int k = 1; k < k_count; ++k) {
        // Coefficient k of channel c is file f_rest[c * (K - 1) + (k - 1)].
        EXPECT_EQ(sh[k * 3 + c], 100 + c * (k_count - 1) + (k - 1) + 1000 * i) << c << " " << k;
      }
    }
  }
}

TEST(GaussianPly, ReadsTheRealInriaFile) {
  const std::string path = std::string(SKYTOPIA_TESTDATA_DIR) + "/inria-sh3-3027.ply";
  const GaussianCloud cloud = read_gaussian_ply(path);
  ASSERT_EQ(cloud.size(), 3027u);
  EXPECT_EQ(cloud.sh_degree, 3);
  ASSERT_TRUE(cloud.consistent());
  expect_activated(cloud);
  // Real captures have their extent in metres and colours near [0, 1].
  EXPECT_LT(cloud.bounds().max.maxCoeff(), 1e4f);
  double mean_red = 0.0;
  for (size_t i = 0; i < cloud.size(); ++i) mean_red += 0.5 + kShC0 * cloud.sh_of(i)[0];
  mean_red /= cloud.size();
  EXPECT_GT(mean_red, -0.5);
  EXPECT_LT(mean_red, 1.5);
}

TEST(GaussianPly, TransposesChannelMajorRestCoefficientsAtEveryDegree) {
  const std::string dir = temp_dir();
  for (int degree = 0; degree <= 3; ++degree) {
    SCOPED_TRACE("degree " + std::to_string(degree));
    const auto columns = float_columns(inria_names(degree, true));
    const std::string path = dir + "/d" + std::to_string(degree) + ".ply";
    write_file(path, vertex_ply("binary_little_endian", columns, rows_for(columns, 3)));
    expect_activated(read_gaussian_ply(path), 3, degree);
  }
}

TEST(GaussianPly, ReadsAsciiAndBigEndian) {
  const std::string dir = temp_dir();
  for (const std::string format : {"ascii", "binary_big_endian"}) {
    SCOPED_TRACE(format);
    const auto columns = float_columns(inria_names(2, true));
    const std::string path = dir + "/" + format + ".ply";
    write_file(path, vertex_ply(format, columns, rows_for(columns, 4)));
    expect_activated(read_gaussian_ply(path), 4, 2);
  }
}

TEST(GaussianPly, ReadsASubsetInAnotherOrderWithUnknownProperties) {
  // No normals, no f_rest, reversed order, doubles and an unknown uchar property in the middle.
  auto names = inria_names(0, false);
  std::reverse(names.begin(), names.end());
  std::vector<Column> columns = float_columns(names);
  columns[2].type = "double";
  columns.insert(columns.begin() + 4, {"uchar", "segment_id"});
  const std::string path = temp_dir() + "/subset.ply";
  write_file(path, vertex_ply("binary_little_endian", columns, rows_for(columns, 2)));
  expect_activated(read_gaussian_ply(path), 2, 0);
}

TEST(GaussianPly, AppliesTheInriaActivations) {
  const auto columns = float_columns(inria_names(0, false));
  std::vector<double> row(columns.size(), 0.0);
  const auto set = [&](const std::string& name, double v) {
    for (size_t j = 0; j < columns.size(); ++j) {
      if (columns[j].name == name) row[j] = v;
    }
  };
  set("opacity", 0.0);
  set("scale_0", 0.0);
  set("scale_1", std::log(0.25));
  set("scale_2", -30.0);
  set("rot_0", 1.0);
  set("rot_1", 1.0);
  set("rot_2", 1.0);
  set("rot_3", 1.0);
  const std::string path = temp_dir() + "/act.ply";
  write_file(path, vertex_ply("binary_little_endian", columns, {row}));
  const GaussianCloud cloud = read_gaussian_ply(path);
  EXPECT_FLOAT_EQ(cloud.opacities[0], 0.5f);
  EXPECT_FLOAT_EQ(cloud.scales[0][0], 1.f);
  EXPECT_FLOAT_EQ(cloud.scales[0][1], 0.25f);
  EXPECT_NEAR(cloud.scales[0][2], std::exp(-30.0), 1e-18);
  EXPECT_TRUE(cloud.rotations[0].isApprox(Eigen::Vector4f(0.5f, 0.5f, 0.5f, 0.5f)));
}

TEST(GaussianPly, RejectsBadContent) {
  const std::string dir = temp_dir();
  const auto columns = float_columns(inria_names(1, true));
  const auto good = rows_for(columns, 3);
  const auto index = [&](const std::string& name) {
    return std::find_if(columns.begin(), columns.end(),
                        [&](const Column& c) { return c.name == name; }) -
           columns.begin();
  };
  const auto check = [&](const std::string& file, const std::string& bytes,
                         const std::string& fragment) {
    const std::string path = dir + "/" + file;
    write_file(path, bytes);
    expect_input_error([&] { read_gaussian_ply(path); }, path, fragment);
  };
  const std::string le = "binary_little_endian";

  auto rows = good;
  rows[1][index("scale_1")] = std::numeric_limits<double>::quiet_NaN();
  check("nan.ply", vertex_ply(le, columns, rows), "vertex 1 property 'scale_1' is NaN");
  check("nan_ascii.ply", vertex_ply("ascii", columns, rows), "vertex 1 property 'scale_1' is NaN");
  rows = good;
  rows[2][index("f_rest_4")] = -std::numeric_limits<double>::infinity();
  check("inf.ply", vertex_ply(le, columns, rows), "vertex 2 property 'f_rest_4' is infinite");
  rows = good;
  rows[0][index("x")] = std::numeric_limits<double>::infinity();
  check("inf_x.ply", vertex_ply(le, columns, rows), "vertex 0 property 'x' is infinite");
  rows = good;
  rows[1][index("scale_0")] = 200.0;
  check("huge_scale.ply", vertex_ply(le, columns, rows), "'scale_0' = 200");
  rows = good;
  for (const char* r : {"rot_0", "rot_1", "rot_2", "rot_3"}) rows[1][index(r)] = 0.0;
  check("zero_rot.ply", vertex_ply(le, columns, rows), "vertex 1 has a zero-length rotation");

  auto twelve = float_columns(inria_names(0, false));
  for (int j = 0; j < 12; ++j) twelve.push_back({"float", "f_rest_" + std::to_string(j)});
  check("rest12.ply", vertex_ply(le, twelve, rows_for(twelve, 1)),
        "has 12 f_rest properties, expected 0, 9, 24 or 45");
  auto gap = columns;
  gap[index("f_rest_8")].name = "f_rest_9";
  check("gap.ply", vertex_ply(le, gap, rows_for(gap, 1)), "no property 'f_rest_8'");
  auto no_opacity = columns;
  no_opacity.erase(no_opacity.begin() + index("opacity"));
  check("no_opacity.ply", vertex_ply(le, no_opacity, rows_for(no_opacity, 1)),
        "element 'vertex' has no property 'opacity'");
  check("no_vertex.ply", "ply\nformat ascii 1.0\nelement point 0\nend_header\n",
        "has no element 'vertex'");

  const std::string full = vertex_ply(le, columns, good);
  check("truncated.ply", full.substr(0, full.size() - 5), "too short");
  check("more_rows.ply", vertex_ply(le, columns, good, 4), "declares 4 rows");
  check("huge_count.ply", vertex_ply(le, columns, good, int64_t{1} << 40),
        "declares 1099511627776 rows");
  check("huge_count_ascii.ply", vertex_ply("ascii", columns, good, int64_t{1} << 40),
        "declares 1099511627776 rows");
  check("empty.ply", "", "empty");
  check("no_end.ply", full.substr(0, full.find("end_header")), "no end_header");
  expect_input_error([&] { read_gaussian_ply(dir + "/missing.ply"); }, dir + "/missing.ply",
                     "cannot be opened");
}

GaussianCloud sample_cloud(int degree, int n) {
  GaussianCloud cloud;
  cloud.sh_degree = degree;
  cloud.resize(n);
  for (int i = 0; i < n; ++i) {
    cloud.positions[i] = {0.5f * i, -1.f * i, 3.f + i};
    cloud.scales[i] = {0.01f + i, 0.02f, 2.f};
    cloud.rotations[i] = Eigen::Vector4f(1.f + i, -2.f, 0.5f, 3.f).normalized();
    cloud.opacities[i] = i == 0 ? 0.f : (i == 1 ? 1.f : 0.37f);
    for (int j = 0; j < cloud.sh_stride(); ++j) cloud.sh_of(i)[j] = 0.01f * j - 0.1f * i;
  }
  return cloud;
}

void expect_near_cloud(const GaussianCloud& a, const GaussianCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.sh_degree, b.sh_degree);
  ASSERT_EQ(a.sh.size(), b.sh.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.positions[i], b.positions[i]) << i;
    EXPECT_TRUE(a.scales[i].isApprox(b.scales[i], 1e-5f)) << i;
    EXPECT_TRUE(a.rotations[i].isApprox(b.rotations[i], 1e-6f)) << i;
    EXPECT_NEAR(a.opacities[i], b.opacities[i], 1e-6f) << i;
  }
  for (size_t j = 0; j < a.sh.size(); ++j) EXPECT_EQ(a.sh[j], b.sh[j]) << j;
}

TEST(GaussianPly, WriteThenReadRoundTrips) {
  const std::string dir = temp_dir();
  for (int degree = 0; degree <= 3; ++degree) {
    SCOPED_TRACE("degree " + std::to_string(degree));
    const GaussianCloud cloud = sample_cloud(degree, 5);
    const std::string path = dir + "/rt" + std::to_string(degree) + ".ply";
    write_gaussian_ply(cloud, path);
    const GaussianCloud back = read_gaussian_ply(path);
    expect_near_cloud(cloud, back);
    EXPECT_GT(back.opacities[0], 0.f);  // clamped, not -inf
    EXPECT_TRUE(std::isfinite(back.opacities[1]));
  }
}

TEST(GaussianPly, WritesTheInriaLayout) {
  // Checked with the generic reader, so that a writer bug cannot hide behind the same reader bug.
  const GaussianCloud cloud = sample_cloud(2, 3);
  const std::string path = temp_dir() + "/layout.ply";
  write_gaussian_ply(cloud, path);
  PlyReader ply(path);
  EXPECT_EQ(ply.header().format, PlyFormat::kBinaryLittleEndian);
  const PlyElement& vertex = ply.element("vertex");
  ASSERT_EQ(vertex.count, 3u);
  const auto names = inria_names(2, true);
  ASSERT_EQ(vertex.properties.size(), names.size());
  for (size_t j = 0; j < names.size(); ++j) {
    EXPECT_EQ(vertex.properties[j].name, names[j]);
    EXPECT_EQ(vertex.properties[j].type, PlyType::kFloat32);
  }
  ply.read_scalars("vertex", names, [&](uint64_t i, const double* v) {
    EXPECT_EQ(v[3], 0.0);  // zero normals, as INRIA writes
    EXPECT_EQ(v[4], 0.0);
    EXPECT_EQ(v[5], 0.0);
    const float* sh = cloud.sh_of(i);
    for (int c = 0; c < 3; ++c) {
      for (int k = 1; k < 9; ++k) EXPECT_EQ(v[9 + c * 8 + (k - 1)], sh[k * 3 + c]);
    }
    EXPECT_NEAR(v[34], std::log(cloud.scales[i][0]), 1e-6);  // scale_0 is stored as a log
  });

  write_gaussian_ply(sample_cloud(0, 1), path);
  EXPECT_EQ(PlyReader(path).element("vertex").find("f_rest_0"), -1);
}

TEST(GaussianPly, RealFileSurvivesARoundTrip) {
  const GaussianCloud cloud =
      read_gaussian_ply(std::string(SKYTOPIA_TESTDATA_DIR) + "/inria-sh3-3027.ply");
  const std::string path = temp_dir() + "/again.ply";
  write_gaussian_ply(cloud, path);
  expect_near_cloud(cloud, read_gaussian_ply(path));
}

TEST(GaussianPly, WriteFailureIsAnInputError) {
  const std::string path = temp_dir() + "/missing_dir/out.ply";
  expect_input_error([&] { write_gaussian_ply(sample_cloud(0, 1), path); }, path,
                     "cannot be written");
}

}  // namespace
}  // namespace skytopia::scene
