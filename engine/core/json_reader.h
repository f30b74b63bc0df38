// Typed reads from untrusted JSON, and whole text files written atomically.
//
//   nlohmann::json j = core::parse_json(text, path);          // InputError if not JSON
//   core::JsonReader r(j, path);
//   float z = static_cast<float>(r.num("flight_altitude.min"));  // dotted keys walk objects
//   Eigen::Vector3f p = r.vec3("start_position");
//   core::write_text_atomic(path, j.dump(2));                  // temporary file, then rename
//
// Every missing key or wrong type becomes one core::InputError naming the input and the key.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "engine/core/error.h"

namespace skytopia::core {

inline nlohmann::json parse_json(const std::string& text, const std::string& source) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw InputError(source, "not valid JSON");
  return j;
}

class JsonReader {
 public:
  JsonReader(const nlohmann::json& j, std::string source) : j_(j), source_(std::move(source)) {}

  const std::string& source() const { return source_; }
  bool has(const std::string& key) const { return j_.is_object() && j_.contains(key); }

  const nlohmann::json& at(const std::string& key) const {
    const nlohmann::json* node = &j_;
    std::string path;
    std::stringstream parts(key);
    for (std::string part; std::getline(parts, part, '.');) {
      path += (path.empty() ? "" : ".") + part;
      if (!node->is_object() || !node->contains(part))
        throw InputError(source_, "missing key '" + path + "'");
      node = &(*node)[part];
    }
    return *node;
  }
  std::string str(const std::string& key) const {
    const nlohmann::json& v = at(key);
    if (!v.is_string()) throw InputError(source_, "'" + key + "' must be a string");
    return v.get<std::string>();
  }
  double num(const std::string& key) const {
    const nlohmann::json& v = at(key);
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      throw InputError(source_, "'" + key + "' must be a finite number");
    return v.get<double>();
  }
  uint64_t count(const std::string& key) const {
    const nlohmann::json& v = at(key);
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<int64_t>() >= 0))
      throw InputError(source_, "'" + key + "' must be a non-negative integer");
    return v.get<uint64_t>();
  }
  Eigen::Vector3f vec3(const std::string& key) const { return vecn<3>(key); }
  template <int N>
  Eigen::Matrix<float, N, 1> vecn(const std::string& key) const {
    return to_vec<N>(at(key), key);
  }
  /// `v` as N finite numbers; `what` names it in the error.
  template <int N>
  Eigen::Matrix<float, N, 1> to_vec(const nlohmann::json& v, const std::string& what) const {
    if (!v.is_array() || v.size() != N)
      throw InputError(source_,
                       "'" + what + "' must be an array of " + std::to_string(N) + " numbers");
    Eigen::Matrix<float, N, 1> out;
    for (int i = 0; i < N; ++i) {
      if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
        throw InputError(source_, "'" + what + "' must hold finite numbers");
      out[i] = v[i].get<float>();
    }
    return out;
  }

 private:
  const nlohmann::json& j_;
  std::string source_;
};

inline std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Replaces `path` with `text` through a temporary file and a rename, so readers never see a
/// half-written file and an interrupted write keeps the old one.
inline void write_text_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc | std::ios::binary);
    if (!out) throw InputError(path, "cannot write");
    out << text;
    if (!out) throw InputError(path, "writing failed");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace skytopia::core
