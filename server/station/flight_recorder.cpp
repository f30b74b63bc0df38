#include "server/station/flight_recorder.h"

#include <nlohmann/json.hpp>

namespace skytopia::server::station {

FlightRecorder::FlightRecorder(EpisodeStore* store, OnFailure failed)
    : store_(store), failed_(std::move(failed)) {}

void FlightRecorder::started(const std::string& flight, int64_t record) {
  finish_unfinished();
  open_[flight] = {record, {}};
}

void FlightRecorder::step(const Telemetry& t) {
  auto it = open_.find(t.flight);
  if (it == open_.end()) return;
  it->second.steps.push_back(step_row(t));
  if (it->second.steps.size() >= kStepsPerWrite) flush(t.flight, it->second);
}

void FlightRecorder::frame(const Frame& f) {
  auto it = open_.find(f.flight);
  if (it == open_.end()) return;
  write(f.flight, it->second, [&] { store_->add_frame(it->second.record, f.step, *f.jpeg); });
}

void FlightRecorder::ended(const std::string& flight, const std::string& kind,
                           const std::string& json) {
  auto it = open_.find(flight);
  if (it == open_.end()) return;
  flush(flight, it->second);
  std::string termination =
      kind == "ended" ? nlohmann::json::parse(json).value("termination", "") : "error";
  std::string result = json;
  if (it->second.failed && kind == "ended") {  // it had ended before its last steps were lost
    termination = "error";
    result = nlohmann::json{{"op", "error"},
                            {"message", "recording failed: its last steps were not stored"}}
                 .dump();
  }
  const int64_t record = it->second.record;
  open_.erase(it);
  finish_unfinished();  // earlier rows first
  try {
    store_->finish(record, termination, result);
  } catch (const std::exception& e) {
    failed_(flight, e.what());
    unfinished_.push_back({record, termination, result});
  }
}

void FlightRecorder::write(const std::string& flight, Open& o, const std::function<void()>& op) {
  if (o.failed) return;
  try {
    op();
  } catch (const std::exception& e) {
    o.failed = true;
    failed_(flight, e.what());
  }
}

void FlightRecorder::flush(const std::string& flight, Open& o) {
  if (!o.steps.empty()) write(flight, o, [&] { store_->add_steps(o.record, o.steps); });
  o.steps.clear();
}

void FlightRecorder::finish_unfinished() {
  std::erase_if(unfinished_, [&](const End& end) {
    try {
      store_->finish(end.record, end.termination, end.result);
      return true;
    } catch (const std::exception&) {
      return false;  // still no room: stays in flight, incomplete if the store is reopened
    }
  });
}

StepRow step_row(const Telemetry& t) {
  StepRow r;
  r.step = t.step;
  r.time = t.time;
  for (int k = 0; k < 3; ++k) {
    r.position[k] = t.position[k];
    r.velocity[k] = t.velocity[k];
  }
  const Eigen::Quaternionf& q = t.orientation;
  r.orientation[0] = q.w(), r.orientation[1] = q.x(), r.orientation[2] = q.y(),
  r.orientation[3] = q.z();
  r.command[0] = t.command_vx, r.command[1] = t.command_vy, r.command[2] = t.command_yaw_rate;
  r.clearance = t.clearance;
  r.goal_distance = t.goal_distance;
  return r;
}

}  // namespace skytopia::server::station
