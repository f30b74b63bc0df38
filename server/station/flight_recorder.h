// What the station's recorder thread does with each flight's messages: the steps in batches, the
// frames and the end, written to the episode store. A write that fails (a full disk) is reported
// once through `failed`, and nothing more of that flight is written. Its end is still tried, and
// retried when a later flight starts or ends, so that the row is finished once there is room.
//
//   station::FlightRecorder rec(&store, [&](const std::string& flight, const std::string& why) {
//     station.recording_failed(flight, why);  // stops the flight with that reason
//   });
//   rec.started("f1", store.begin(info));
//   rec.step(telemetry);               // for every step of f1
//   rec.frame(frame);
//   rec.ended("f1", "ended", result_json);
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "server/station/episode_store.h"
#include "server/station/topic_bus.h"

namespace skytopia::server::station {

class FlightRecorder {
 public:
  using OnFailure = std::function<void(const std::string& flight, const std::string& why)>;
  static constexpr size_t kStepsPerWrite = 50;  ///< at most this many steps lost to a crash

  FlightRecorder(EpisodeStore* store, OnFailure failed);
  /// Messages of `flight` go to the store's row `record` from now on.
  void started(const std::string& flight, int64_t record);
  void step(const Telemetry& t);
  void frame(const Frame& f);
  /// The flight's end: kind "ended" with its result JSON, or "error" with the error message.
  void ended(const std::string& flight, const std::string& kind, const std::string& json);
  /// Rows whose end could not be written yet (a failure to write one is also reported).
  size_t unfinished() const { return unfinished_.size(); }

 private:
  struct Open {
    int64_t record;
    std::vector<StepRow> steps;
    bool failed = false;
  };
  struct End {  // a row's end, still to be written
    int64_t record;
    std::string termination, result;
  };
  void write(const std::string& flight, Open& o, const std::function<void()>& op);
  void flush(const std::string& flight, Open& o);
  void finish_unfinished();

  EpisodeStore* store_;
  OnFailure failed_;
  std::map<std::string, Open> open_;
  std::vector<End> unfinished_;
};

/// A telemetry message as the store's row.
StepRow step_row(const Telemetry& t);

}  // namespace skytopia::server::station
