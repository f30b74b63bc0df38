// Expert demonstrations on disk: what `skytopia collect` records and training reads.
//
//   eval::DemoWriter out("data/train");              // creates it, or resumes it
//   if (!out.done("indoor-01", 3)) out.write_flight(flight);   // atomic: all of a flight or none
//   std::vector<eval::FlightInfo> all = eval::list_flights("data/train");
//   eval::FlightSteps s = eval::read_steps(all[0]);   // [steps][kDemoColumns] float32
//
// Layout (README, "Demonstrations"):
//   DIR/manifest.json                 format, rate, image size, column names, one entry per flight
//   DIR/<scene>/<NNNN>/flight.json    the episode, the outcome and the step count
//   DIR/<scene>/<NNNN>/steps.f32      little-endian float32 rows of kDemoColumns (below)
//   DIR/<scene>/<NNNN>/frames/<TTTTTT>.jpg   the 256² view the expert saw before step T
//   DIR/<scene>/<NNNN>/goal.jpg       the view at the goal pose (the final image goal)
//   DIR/<scene>/<NNNN>.failed         an episode the expert did not complete (skipped on resume)
// Every step of a flight is kept at 50 Hz, so training can cut 8-frame clips anywhere and take
// goal views 0.5–4 s (25–200 steps) ahead from the same flight. A flight is written into a
// temporary folder and renamed into place, so an interrupted run leaves only complete flights; the
// manifest is rebuilt from the folders, so it never disagrees with them.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "engine/eval/episode.h"
#include "engine/eval/metrics.h"
#include "engine/render/frame.h"

namespace skytopia::eval {

/// Columns of steps.f32: the step index, the 13-d state the expert saw (goal vector always filled),
/// the action executed (vx, vy, yaw_rate), the true position and yaw, and the goal position.
inline constexpr std::array<std::string_view, 24> kDemoColumnNames = {
    "step",       "vx", "vy", "vz", "wx",  "wy",     "wz",     "gx",
    "gy",         "gz", "qw", "qx", "qy",  "qz",     "a_vx",   "a_vy",
    "a_yaw_rate", "x",  "y",  "z",  "yaw", "goal_x", "goal_y", "goal_z"};
inline constexpr int kDemoColumns = static_cast<int>(kDemoColumnNames.size());
/// The index of the column called `name` (kDemoColumns when there is none).
constexpr int demo_column(std::string_view name) {
  return static_cast<int>(std::find(kDemoColumnNames.begin(), kDemoColumnNames.end(), name) -
                          kDemoColumnNames.begin());
}
inline constexpr int kDemoRateHz = 50;

struct Flight {
  Episode episode;
  EpisodeOutcome outcome;
  std::vector<std::array<float, kDemoColumns>> steps;
  std::vector<std::vector<uint8_t>> frames;  ///< JPEG, one per step
  std::vector<uint8_t> goal_view;            ///< JPEG
  int index = 0;                             ///< the episode's index within its scene
};

class DemoWriter {
 public:
  /// Creates `dir` if needed and removes temporary folders an interrupted run left behind.
  explicit DemoWriter(std::string dir);
  /// True when flight `index` of `scene` is complete on disk, or was marked failed.
  bool done(const std::string& scene, int index) const;
  /// Successful flights of `scene` already on disk.
  int flights(const std::string& scene) const;
  void write_flight(const Flight& flight);
  void mark_failed(const std::string& scene, int index, std::string_view reason);
  /// Rewrites manifest.json from the flight folders.
  void write_manifest() const;
  const std::string& dir() const { return dir_; }

 private:
  std::string flight_dir(const std::string& scene, int index) const;
  std::string dir_;
};

struct FlightInfo {
  std::string dir;  ///< the flight's folder
  std::string scene_id;
  std::string episode_id;
  int steps = 0;
};

/// Every complete flight under `dir`, ordered by scene and index.
std::vector<FlightInfo> list_flights(const std::string& dir);

struct FlightSteps {
  int rows = 0;
  std::vector<float> values;  ///< [rows][kDemoColumns]
  float at(int row, int column) const {
    return values[static_cast<size_t>(row) * kDemoColumns + column];
  }
};
/// Throws core::InputError naming the file when it is not a whole number of rows.
FlightSteps read_steps(const FlightInfo& flight);
/// frames/<TTTTTT>.jpg of step `step`.
std::string frame_path(const FlightInfo& flight, int step);

}  // namespace skytopia::eval
