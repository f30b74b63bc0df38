// Demonstrations on disk: what `skytopia collect` records and training reads (docs/data.md).
//
//   eval::DemoWriter out("data/train", 64);                // creates it, or resumes it
//   if (!out.done(eval::flight_key("indoor-01", 0, 3))) out.write_flight(flight);
//   out.close();                               // closes the open shard, rewrites manifest.json
//   std::vector<eval::FlightInfo> all = eval::list_flights("data/train");
//   eval::FlightSteps s = eval::read_steps(all[0]);        // [steps][kDemoColumns] float32
//   std::string frames = eval::read_member(all[0].shard, all[0].frames);   // .npy bytes
//
// Layout (format "skytopia-demos", version 2):
//   DIR/manifest.json       the index, rebuilt from the shards: image size, rate, columns, and
//                           per flight its shard, key, outcome and the offsets of its members
//   DIR/shards/NNNNNN.tar   ustar archives of many flights each, grouped as WebDataset groups
//                           samples, by KEY = <scene>/r<round>/<NNNN>:
//     KEY.json              the episode, the outcome and how the flight was flown
//     KEY.steps.npy         float32 [T][kDemoColumns], one row per 50 Hz control step
//     KEY.frames.npy        uint8 [T][S][S][3]: the view before each step, area-averaged from the
//                           evaluation camera's render exactly as a deployed policy resizes it
//     KEY.goals.npy         uint8 [G][S][S][3]: the level view at each subgoal of the reference
//                           path, as EpisodeRunner shows it in image-goal mode (the last: the goal)
//     KEY.depth.npy         uint8 [T][S][S]: each view's expected depth, area-averaged, in
//                           decimetres (255: 25.5 m or more, or the sky); an auxiliary target
// A shard is written as NNNNNN.tar.tmp and renamed when it is closed, so an interrupted run loses
// only the open shard's flights, which a resumed run flies again. One writer per folder.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "engine/eval/episode.h"
#include "engine/eval/metrics.h"
#include "engine/eval/tar_archive.h"

namespace skytopia::eval {

/// Columns of KEY.steps.npy: the step index; the 13-d state before the step with the goal vector
/// always filled; the label (the expert's clean command at the state visited); the true pose and
/// the goal; the command executed (after the vehicle's limits: the label plus DART noise, or the
/// learner's in a DAgger round); the image-goal subgoal shown at the step; whether the drone has
/// arrived and is holding; whether the expert (not the learner) flew the step.
inline constexpr std::array<std::string_view, 30> kDemoColumnNames = {
    "step",       "vx",   "vy",         "vz",      "wx",      "wy",           "wz",     "gx",
    "gy",         "gz",   "qw",         "qx",      "qy",      "qz",           "a_vx",   "a_vy",
    "a_yaw_rate", "x",    "y",          "z",       "yaw",     "goal_x",       "goal_y", "goal_z",
    "e_vx",       "e_vy", "e_yaw_rate", "subgoal", "holding", "expert_flying"};
inline constexpr int kDemoColumns = static_cast<int>(kDemoColumnNames.size());
/// The index of the column called `name` (kDemoColumns when there is none).
constexpr int demo_column(std::string_view name) {
  return static_cast<int>(std::find(kDemoColumnNames.begin(), kDemoColumnNames.end(), name) -
                          kDemoColumnNames.begin());
}
inline constexpr int kDemoRateHz = 50;
inline constexpr int kDemoFormatVersion = 2;

/// How a flight was flown, stored in KEY.json.
struct Recording {
  int round = 0;               ///< 0: the expert's flights; k ≥ 1: DAgger round k
  float dart_sigma = 0.f;      ///< std of the noise added to the executed command
  float beta = 1.f;            ///< P(the expert flies a chunk) in a DAgger round
  std::string learner;         ///< the checkpoint flown in a DAgger round
  std::string mode = "point";  ///< the learner's goal mode
  int hold_steps = 0;          ///< steps flown on after arrival
  int arrival_step = -1;       ///< the first row at which the drone had arrived; -1 if never
};

struct Flight {
  Episode episode;
  EpisodeOutcome outcome;
  Recording recording;
  int index = 0;       ///< the episode's index within its scene and round
  int image_size = 0;  ///< S
  std::vector<std::array<float, kDemoColumns>> steps;
  std::vector<uint8_t> frames;      ///< [steps][S][S][3]
  std::vector<uint8_t> goal_views;  ///< [subgoals][S][S][3]
  std::vector<uint8_t> depth;       ///< [steps][S][S], decimetres
};

/// KEY of flight `index` of `scene` in `round`.
std::string flight_key(std::string_view scene, int round, int index);

class DemoWriter {
 public:
  /// Creates `dir` if needed, removes shards an interrupted run left open, and reads the keys of
  /// the flights already on disk. Throws core::InputError naming `dir` when it holds
  /// demonstrations of another image size or format.
  DemoWriter(std::string dir, int image_size, int flights_per_shard = 32);
  /// Closes the open shard (errors are lost here: call close() to see them).
  ~DemoWriter();
  DemoWriter(const DemoWriter&) = delete;
  DemoWriter& operator=(const DemoWriter&) = delete;

  bool done(const std::string& key) const { return keys_.count(key) != 0; }
  /// Flights of `scene` in `round` on disk or in the open shard.
  int flights(std::string_view scene, int round) const;
  /// Appends the flight to the open shard, which is closed when it is full.
  void write_flight(const Flight& flight);
  /// Closes the open shard, if any, and rewrites manifest.json.
  void close();
  const std::string& dir() const { return dir_; }
  /// Flights on disk or in the open shard, in every round.
  size_t size() const { return keys_.size(); }

 private:
  void close_shard();
  std::string dir_;
  int image_size_;
  int per_shard_;
  std::set<std::string> keys_;
  std::unique_ptr<TarWriter> shard_;
  std::string shard_final_;
  int in_shard_ = 0;
};

struct FlightInfo {
  std::string shard;  ///< the archive's path
  std::string key;
  std::string scene_id;
  std::string episode_id;
  Episode episode;
  Recording recording;
  std::string termination;
  int steps = 0;
  int image_size = 0;
  TarMember steps_member, frames, goals, depth;  ///< KEY.steps.npy, .frames, .goals, .depth
};

/// Every flight in the shards under `dir`, ordered by key. Throws core::InputError naming the
/// folder or the damaged shard.
std::vector<FlightInfo> list_flights(const std::string& dir);

struct FlightSteps {
  int rows = 0;
  std::vector<float> values;  ///< [rows][kDemoColumns]
  float at(int row, int column) const {
    return values[static_cast<size_t>(row) * kDemoColumns + column];
  }
};
/// Throws core::InputError naming the shard and member when the array is not [steps][columns].
FlightSteps read_steps(const FlightInfo& flight);

/// Where the elements of a uint8 [n][S][S][channels] .npy member start in its shard, and n (with
/// channels 1 the shape is [n][S][S]); throws core::InputError naming the member when its shape is
/// not that.
struct ViewArray {
  uint64_t offset = 0;
  int count = 0;
};
ViewArray locate_views(const FlightInfo& flight, const TarMember& member, int channels = 3);

}  // namespace skytopia::eval
