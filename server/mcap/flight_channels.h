// The Foxglove channels of a flight (server/foxglove/flight_channels.h, shared with the live
// endpoint) fed from the episode store's rows: the one place a stored step becomes a BodyState.
//
//   for (const mcap::ChannelDef& c : mcap::flight_channels()) ...
//   writer.add_message(channel[mcap::ChannelKind::kPose], t,
//                      foxglove::pose_json(t, mcap::body_state(step_row)));
//
// The store keeps quaternions w, x, y, z; a NaN it kept as NULL comes back as NaN and is written
// as JSON null.
#pragma once

#include <cstdint>
#include <string>

#include "server/foxglove/flight_channels.h"
#include "server/station/episode_store.h"

namespace skytopia::server::mcap {

using foxglove::camera_json;
using foxglove::camera_tf_json;
using foxglove::ChannelDef;
using foxglove::ChannelKind;
using foxglove::flight_channels;
using foxglove::goal_json;
using foxglove::kBodyFrame;
using foxglove::kCameraFrame;
using foxglove::kChannelKinds;
using foxglove::kMessageEncoding;
using foxglove::kSchemaEncoding;
using foxglove::kWorldFrame;
using foxglove::planned_path_json;
using foxglove::schema_json;

/// A stored step as the channels' body state.
foxglove::BodyState body_state(const station::StepRow& step);

}  // namespace skytopia::server::mcap
