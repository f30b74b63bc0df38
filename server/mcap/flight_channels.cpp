#include "server/mcap/flight_channels.h"

namespace skytopia::server::mcap {

foxglove::BodyState body_state(const station::StepRow& s) {
  foxglove::BodyState b;
  b.step = s.step;
  b.time = s.time;
  b.position = {s.position[0], s.position[1], s.position[2]};
  b.orientation = {s.orientation[0], s.orientation[1], s.orientation[2], s.orientation[3]};
  b.velocity = {s.velocity[0], s.velocity[1], s.velocity[2]};
  b.command = {s.command[0], s.command[1], s.command[2]};
  b.clearance = s.clearance;
  b.goal_distance = s.goal_distance;
  return b;
}

std::string pose_json(uint64_t log_time, const station::StepRow& step) {
  return foxglove::pose_json(log_time, body_state(step));
}

std::string body_tf_json(uint64_t log_time, const station::StepRow& step) {
  return foxglove::body_tf_json(log_time, body_state(step));
}

std::string telemetry_json(uint64_t log_time, const station::StepRow& step) {
  return foxglove::telemetry_json(log_time, body_state(step));
}

}  // namespace skytopia::server::mcap
