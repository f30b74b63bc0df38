#include "engine/eval/demonstrations.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"

namespace skytopia::eval {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFlightFile = "flight.json";
constexpr const char* kStepsFile = "steps.f32";

std::string index_name(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04d", index);
  return buf;
}

void write_bytes(const fs::path& path, const void* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) throw core::InputError(path.string(), "cannot write");
}

}  // namespace

DemoWriter::DemoWriter(std::string dir) : dir_(std::move(dir)) {
  fs::create_directories(dir_);
  // Temporary flight folders are what an interrupted write leaves; they are never complete.
  for (const fs::directory_entry& scene : fs::directory_iterator(dir_)) {
    if (!scene.is_directory()) continue;
    for (const fs::directory_entry& f : fs::directory_iterator(scene.path()))
      if (f.path().extension() == ".tmp") fs::remove_all(f.path());
  }
}

std::string DemoWriter::flight_dir(const std::string& scene, int index) const {
  return (fs::path(dir_) / scene / index_name(index)).string();
}

bool DemoWriter::done(const std::string& scene, int index) const {
  const std::string d = flight_dir(scene, index);
  return fs::exists(fs::path(d) / kFlightFile) || fs::exists(d + ".failed");
}

int DemoWriter::flights(const std::string& scene) const {
  int n = 0;
  const fs::path root = fs::path(dir_) / scene;
  if (!fs::is_directory(root)) return 0;
  for (const fs::directory_entry& f : fs::directory_iterator(root))
    if (f.is_directory() && fs::exists(f.path() / kFlightFile)) ++n;
  return n;
}

void DemoWriter::write_flight(const Flight& flight) {
  const std::string final_dir = flight_dir(flight.episode.scene_id, flight.index);
  const fs::path tmp = final_dir + ".tmp";
  fs::remove_all(tmp);
  fs::create_directories(tmp / "frames");
  for (size_t t = 0; t < flight.frames.size(); ++t) {
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.jpg", t);
    write_bytes(tmp / "frames" / name, flight.frames[t].data(), flight.frames[t].size());
  }
  write_bytes(tmp / "goal.jpg", flight.goal_view.data(), flight.goal_view.size());
  write_bytes(tmp / kStepsFile, flight.steps.data(), flight.steps.size() * sizeof(flight.steps[0]));
  EpisodeSet one;
  one.episodes.push_back(flight.episode);
  const json meta = {
      {"format", "skytopia-flight"},
      {"version", 1},
      {"episode", json::parse(format_episodes(one))["episodes"][0]},
      {"termination", termination_name(flight.outcome.termination)},
      {"steps", flight.steps.size()},
      {"frames", flight.frames.size()},
      {"path_length", flight.outcome.path_length},
      {"final_distance", flight.outcome.final_distance},
  };
  // flight.json goes last: its presence is what marks the flight complete.
  core::write_text_atomic((tmp / kFlightFile).string(), meta.dump(1) + "\n");
  fs::remove_all(final_dir);
  fs::rename(tmp, final_dir);
}

void DemoWriter::mark_failed(const std::string& scene, int index, std::string_view reason) {
  fs::create_directories(fs::path(dir_) / scene);
  core::write_text_atomic(flight_dir(scene, index) + ".failed", std::string(reason) + "\n");
}

void DemoWriter::write_manifest() const {
  json flights = json::array();
  for (const FlightInfo& f : list_flights(dir_))
    flights.push_back({{"scene_id", f.scene_id},
                       {"episode_id", f.episode_id},
                       {"dir", fs::relative(f.dir, dir_).string()},
                       {"steps", f.steps}});
  json columns = json::array();
  for (std::string_view c : kDemoColumnNames) columns.push_back(c);
  const json manifest = {{"format", "skytopia-demos"}, {"version", 1},
                         {"rate_hz", kDemoRateHz},     {"image_size", {256, 256}},
                         {"columns", columns},         {"flights", flights}};
  core::write_text_atomic((fs::path(dir_) / "manifest.json").string(), manifest.dump(1) + "\n");
}

std::vector<FlightInfo> list_flights(const std::string& dir) {
  std::vector<FlightInfo> out;
  if (!fs::is_directory(dir)) throw core::InputError(dir, "not a folder of demonstrations");
  std::vector<fs::path> scenes;
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    if (e.is_directory()) scenes.push_back(e.path());
  std::sort(scenes.begin(), scenes.end());
  for (const fs::path& scene : scenes) {
    std::vector<fs::path> flights;
    for (const fs::directory_entry& f : fs::directory_iterator(scene))
      if (f.is_directory() && fs::exists(f.path() / kFlightFile)) flights.push_back(f.path());
    std::sort(flights.begin(), flights.end());
    for (const fs::path& f : flights) {
      const std::string source = (f / kFlightFile).string();
      const json j = core::parse_json(core::read_text_file(source), source);
      const core::JsonReader r(j, source);
      out.push_back({f.string(), r.str("episode.scene_id"), r.str("episode.episode_id"),
                     static_cast<int>(r.count("steps"))});
    }
  }
  return out;
}

FlightSteps read_steps(const FlightInfo& flight) {
  const std::string path = (fs::path(flight.dir) / kStepsFile).string();
  const std::string bytes = core::read_text_file(path);
  const size_t row = sizeof(float) * kDemoColumns;
  if (bytes.size() % row != 0)
    throw core::InputError(path, "size " + std::to_string(bytes.size()) +
                                     " is not a whole number of " + std::to_string(row) +
                                     "-byte rows");
  FlightSteps s;
  s.rows = static_cast<int>(bytes.size() / row);
  s.values.resize(bytes.size() / sizeof(float));
  std::copy(bytes.begin(), bytes.end(), reinterpret_cast<char*>(s.values.data()));
  return s;
}

std::string frame_path(const FlightInfo& flight, int step) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.jpg", step);
  return (fs::path(flight.dir) / "frames" / name).string();
}

}  // namespace skytopia::eval
