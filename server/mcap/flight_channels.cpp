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

}  // namespace skytopia::server::mcap
