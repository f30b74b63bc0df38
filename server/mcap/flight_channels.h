// The channels of a flight as Foxglove and Lichtblick show them: topics, schemas and each message's
// JSON, defined once here for the MCAP export (episode_mcap.h) and the live Foxglove endpoint.
//
//   for (const mcap::ChannelDef& c : mcap::flight_channels())
//     channel[c.kind] = writer.add_channel(schema_id[c.schema], prefix + std::string(c.topic),
//                                          mcap::kMessageEncoding);
//   writer.add_message(channel[mcap::ChannelKind::kPose], t, mcap::pose_json(t, step_row));
//
// Schemas are JSON Schemas (encoding "jsonschema") and messages JSON (encoding "json"). The camera,
// poses, paths and transforms use Foxglove's well-known schemas (foxglove.CompressedImage,
// foxglove.PoseInFrame, foxglove.PosesInFrame, foxglove.FrameTransform), which their 3D, Image and
// Plot panels understand without configuration; the telemetry is our own skytopia.Telemetry.
// Frames: "world" (z up), "body" (FLU, moved by /tf at every step) and "camera" (OpenCV optical,
// fixed on the body by one /tf message at the start, from render::CameraMount's default).
// Quaternions are written x, y, z, w as Foxglove wants; the store keeps w, x, y, z. A NaN in a
// stored step (SQLite keeps it as NULL) is written as JSON null.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "engine/eval/episode.h"
#include "server/station/episode_store.h"

namespace skytopia::server::mcap {

inline constexpr std::string_view kSchemaEncoding = "jsonschema";
inline constexpr std::string_view kMessageEncoding = "json";
inline constexpr std::string_view kWorldFrame = "world", kBodyFrame = "body",
                                  kCameraFrame = "camera";

enum class ChannelKind { kCamera, kPose, kTf, kTelemetry, kGoal, kPlannedPath };
inline constexpr size_t kChannelKinds = 6;

struct ChannelDef {
  ChannelKind kind;
  std::string_view topic;   ///< "/pose"; a comparison's runs put "/<agent>" in front
  std::string_view schema;  ///< a name schema_json knows
  std::string_view what;    ///< one line for docs and --help
};

/// The channels of one flight, in the order of ChannelKind.
std::span<const ChannelDef> flight_channels();
/// The JSON Schema text of a schema that flight_channels names; throws core::InternalError for
/// any other name.
std::string schema_json(std::string_view schema);

/// foxglove.CompressedImage: the JPEG the camera saw, base64 in "data", in frame "camera".
std::string camera_json(uint64_t log_time, std::span<const uint8_t> jpeg);
/// foxglove.PoseInFrame: the body's pose in "world".
std::string pose_json(uint64_t log_time, const station::StepRow& step);
/// foxglove.FrameTransform world → body.
std::string body_tf_json(uint64_t log_time, const station::StepRow& step);
/// foxglove.FrameTransform body → camera, fixed.
std::string camera_tf_json(uint64_t log_time);
/// skytopia.Telemetry: step, command, velocity, clearance and goal distance.
std::string telemetry_json(uint64_t log_time, const station::StepRow& step);
/// foxglove.PoseInFrame: the goal position, heading its goal yaw.
std::string goal_json(uint64_t log_time, const eval::Episode& episode);
/// foxglove.PosesInFrame: the expert planner's reference path, each pose heading along it.
std::string planned_path_json(uint64_t log_time, const eval::Episode& episode);

}  // namespace skytopia::server::mcap
