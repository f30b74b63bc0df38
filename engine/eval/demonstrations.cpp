#include "engine/eval/demonstrations.h"

#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/json_reader.h"
#include "engine/eval/npy.h"

namespace skytopia::eval {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kManifest = "manifest.json";

fs::path shard_dir(const std::string& dir) { return fs::path(dir) / "shards"; }

std::string shard_name(int n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06d.tar", n);
  return buf;
}

json recording_json(const Recording& r) {
  return {{"round", r.round},
          {"dart_sigma", r.dart_sigma},
          {"beta", r.beta},
          {"learner", r.learner},
          {"mode", r.mode},
          {"hold_steps", r.hold_steps},
          {"arrival_step", r.arrival_step}};
}

Recording parse_recording(const core::JsonReader& r) {
  Recording out;
  out.round = static_cast<int>(r.num("recording.round"));
  out.dart_sigma = static_cast<float>(r.num("recording.dart_sigma"));
  out.beta = static_cast<float>(r.num("recording.beta"));
  out.learner = r.str("recording.learner");
  out.mode = r.str("recording.mode");
  out.hold_steps = static_cast<int>(r.num("recording.hold_steps"));
  out.arrival_step = static_cast<int>(r.num("recording.arrival_step"));
  return out;
}

std::string flight_meta(const Flight& f, const std::string& key) {
  const json meta = {
      {"format", "skytopia-flight"},
      {"version", kDemoFormatVersion},
      {"key", key},
      {"image_size", f.image_size},
      {"episode", json::parse(format_episode(f.episode))},
      {"termination", termination_name(f.outcome.termination)},
      {"steps", f.steps.size()},
      {"path_length", f.outcome.path_length},
      {"final_distance", f.outcome.final_distance},
      {"recording", recording_json(f.recording)},
  };
  return meta.dump(1) + "\n";
}

// A folder written by the version-1 collector has a manifest of version 1 and no shards.
void refuse_other_format(const std::string& dir) {
  const fs::path manifest = fs::path(dir) / kManifest;
  if (!fs::exists(manifest)) return;
  const json j = core::parse_json(core::read_text_file(manifest.string()), manifest.string());
  if (j.value("version", 0) != kDemoFormatVersion)
    throw core::InputError(dir, "holds demonstrations of format version " +
                                    std::to_string(j.value("version", 0)) + "; this build reads " +
                                    std::to_string(kDemoFormatVersion) +
                                    " (shards): collect them again into a new folder");
}

// KEY.json's parsed flight, with its shard and members filled in.
FlightInfo flight_info(const std::string& shard, const std::string& key, const std::string& text,
                       const std::map<std::string, TarMember>& members) {
  const std::string source = shard + ":" + key + ".json";
  const json j = core::parse_json(text, source);
  const core::JsonReader r(j, source);
  FlightInfo f;
  f.shard = shard;
  f.key = key;
  f.episode = parse_episode(r.at("episode").dump(), source);
  f.scene_id = f.episode.scene_id;
  f.episode_id = f.episode.episode_id;
  f.recording = parse_recording(r);
  f.termination = r.str("termination");
  f.steps = static_cast<int>(r.count("steps"));
  f.image_size = static_cast<int>(r.count("image_size"));
  const auto member = [&](const char* suffix) {
    const auto it = members.find(key + suffix);
    if (it == members.end()) throw core::InputError(shard, "flight " + key + " has no " + suffix);
    return it->second;
  };
  f.steps_member = member(".steps.npy");
  f.frames = member(".frames.npy");
  f.goals = member(".goals.npy");
  f.depth = member(".depth.npy");
  return f;
}

std::vector<FlightInfo> flights_in_shard(const std::string& shard) {
  std::map<std::string, TarMember> members;
  for (const TarMember& m : list_tar(shard)) members[m.name] = m;
  std::vector<FlightInfo> out;
  for (const auto& [name, m] : members) {
    constexpr std::string_view kJson = ".json";
    if (name.size() <= kJson.size() ||
        name.compare(name.size() - kJson.size(), kJson.size(), kJson))
      continue;
    const std::string key = name.substr(0, name.size() - kJson.size());
    out.push_back(flight_info(shard, key, read_member(shard, m), members));
  }
  return out;
}

void write_manifest(const std::string& dir, int image_size) {
  json flights = json::array();
  for (const FlightInfo& f : list_flights(dir)) {
    const auto span = [](const TarMember& m) { return json{m.offset, m.size}; };
    flights.push_back({{"key", f.key},
                       {"shard", fs::relative(f.shard, dir).string()},
                       {"scene_id", f.scene_id},
                       {"episode_id", f.episode_id},
                       {"round", f.recording.round},
                       {"termination", f.termination},
                       {"steps", f.steps},
                       {"members",
                        {{"steps", span(f.steps_member)},
                         {"frames", span(f.frames)},
                         {"goals", span(f.goals)},
                         {"depth", span(f.depth)}}}});
  }
  json columns = json::array();
  for (std::string_view c : kDemoColumnNames) columns.push_back(c);
  const json manifest = {{"format", "skytopia-demos"}, {"version", kDemoFormatVersion},
                         {"rate_hz", kDemoRateHz},     {"image_size", image_size},
                         {"columns", columns},         {"flights", flights}};
  core::write_text_atomic((fs::path(dir) / kManifest).string(), manifest.dump(1) + "\n");
}

}  // namespace

std::string flight_key(std::string_view scene, int round, int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "/r%d/%04d", round, index);
  return std::string(scene) + buf;
}

DemoWriter::DemoWriter(std::string dir, int image_size, int flights_per_shard)
    : dir_(std::move(dir)), image_size_(image_size), per_shard_(std::max(1, flights_per_shard)) {
  std::error_code ec;
  fs::create_directories(shard_dir(dir_), ec);
  if (ec) throw core::InputError(dir_, "cannot create the folder: " + ec.message());
  refuse_other_format(dir_);
  // Open shards are what an interrupted run leaves; their flights are flown again.
  for (const fs::directory_entry& e : fs::directory_iterator(shard_dir(dir_)))
    if (e.path().extension() == ".tmp") fs::remove(e.path());
  for (const FlightInfo& f : list_flights(dir_)) {
    if (f.image_size != image_size_)
      throw core::InputError(dir_, "holds " + std::to_string(f.image_size) +
                                       "² flights; this run "
                                       "records " +
                                       std::to_string(image_size_) + "²: use another folder");
    keys_.insert(f.key);
  }
}

DemoWriter::~DemoWriter() {
  try {
    close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skytopia: %s\n", e.what());
  }
}

int DemoWriter::flights(std::string_view scene, int round) const {
  const std::string prefix = std::string(scene) + "/r" + std::to_string(round) + "/";
  int n = 0;
  for (const std::string& k : keys_) n += k.compare(0, prefix.size(), prefix) == 0;
  return n;
}

void DemoWriter::write_flight(const Flight& f) {
  SKY_DEMAND(f.image_size == image_size_);
  const size_t view = static_cast<size_t>(f.image_size) * f.image_size * 3;
  SKY_DEMAND(f.frames.size() == f.steps.size() * view);
  SKY_DEMAND(f.goal_views.size() % view == 0);
  SKY_DEMAND(f.depth.size() * 3 == f.frames.size());
  const std::string key = flight_key(f.episode.scene_id, f.recording.round, f.index);
  if (!shard_) {
    int next = 0;
    for (const fs::directory_entry& e : fs::directory_iterator(shard_dir(dir_)))
      if (e.path().extension() == ".tar") next = std::max(next, std::stoi(e.path().stem()) + 1);
    shard_final_ = (shard_dir(dir_) / shard_name(next)).string();
    shard_ = std::make_unique<TarWriter>(shard_final_ + ".tmp");
  }
  const int64_t t = static_cast<int64_t>(f.steps.size()), s = f.image_size;
  const int64_t g = static_cast<int64_t>(f.goal_views.size() / view);
  shard_->add(key + ".json", flight_meta(f, key));
  shard_->add(key + ".steps.npy", npy_bytes(kFloat32, {t, kDemoColumns}, f.steps.data()));
  shard_->add(key + ".frames.npy", npy_bytes(kUint8, {t, s, s, 3}, f.frames.data()));
  shard_->add(key + ".goals.npy", npy_bytes(kUint8, {g, s, s, 3}, f.goal_views.data()));
  shard_->add(key + ".depth.npy", npy_bytes(kUint8, {t, s, s}, f.depth.data()));
  keys_.insert(key);
  if (++in_shard_ >= per_shard_) close_shard();
}

void DemoWriter::close_shard() {
  if (!shard_) return;
  shard_->close();
  fs::rename(shard_->path(), shard_final_);
  shard_.reset();
  in_shard_ = 0;
  write_manifest(dir_, image_size_);
}

void DemoWriter::close() {
  if (shard_) {
    close_shard();  // which rewrites the manifest
  } else {
    write_manifest(dir_, image_size_);
  }
}

std::vector<FlightInfo> list_flights(const std::string& dir) {
  if (!fs::is_directory(dir)) throw core::InputError(dir, "not a folder of demonstrations");
  refuse_other_format(dir);
  std::vector<std::string> shards;
  if (fs::is_directory(shard_dir(dir)))
    for (const fs::directory_entry& e : fs::directory_iterator(shard_dir(dir)))
      if (e.path().extension() == ".tar") shards.push_back(e.path().string());
  std::sort(shards.begin(), shards.end());
  std::vector<FlightInfo> out;
  for (const std::string& shard : shards)
    for (FlightInfo& f : flights_in_shard(shard)) out.push_back(std::move(f));
  std::sort(out.begin(), out.end(),
            [](const FlightInfo& a, const FlightInfo& b) { return a.key < b.key; });
  return out;
}

FlightSteps read_steps(const FlightInfo& flight) {
  const std::string source = flight.shard + ":" + flight.key + ".steps.npy";
  const std::string bytes = read_member(flight.shard, flight.steps_member);
  const NpyArray a = parse_npy(bytes, source);
  if (a.type != kFloat32 || a.shape.size() != 2 || a.shape[1] != kDemoColumns)
    throw core::InputError(source,
                           "is not a float32 [steps][" + std::to_string(kDemoColumns) + "] array");
  FlightSteps s;
  s.rows = static_cast<int>(a.shape[0]);
  s.values.assign(a.as<float>(), a.as<float>() + a.count());
  return s;
}

ViewArray locate_views(const FlightInfo& flight, const TarMember& member, int channels) {
  const std::string source = flight.shard + ":" + member.name;
  TarMember head = member;
  head.size = std::min<uint64_t>(member.size, 512);
  const NpyHeader h = parse_npy_header(read_member(flight.shard, head), member.size, source);
  const int64_t s = flight.image_size;
  const bool rgb = channels != 1;
  if (h.type != kUint8 || h.shape.size() != (rgb ? 4u : 3u) || h.shape[1] != s || h.shape[2] != s ||
      (rgb && h.shape[3] != channels))
    throw core::InputError(
        source, "is not a uint8 [n][" + std::to_string(s) + "][" + std::to_string(s) + "]" +
                    (rgb ? "[" + std::to_string(channels) + "]" : "") + " array");
  return {member.offset + h.data_offset, static_cast<int>(h.shape[0])};
}

}  // namespace skytopia::eval
