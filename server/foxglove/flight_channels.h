// The channels of a flight as Foxglove and Lichtblick show them: topics, schemas and each message's
// JSON, defined once here for the MCAP export (server/mcap) and the live Foxglove endpoint
// (server/station's foxglove_live.h), so a recording and a live flight look the same.
//
//   for (const foxglove::ChannelDef& c : foxglove::flight_channels())
//     channel[c.kind] = writer.add_channel(schema_id[c.schema], prefix + std::string(c.topic),
//                                          foxglove::kMessageEncoding);
//   writer.add_message(channel[foxglove::ChannelKind::kPose], t, foxglove::pose_json(t, body));
//
// Schemas are JSON Schemas (encoding "jsonschema") and messages JSON (encoding "json"). The camera,
// poses, paths and transforms use Foxglove's well-known schemas (foxglove.CompressedImage,
// foxglove.PoseInFrame, foxglove.PosesInFrame, foxglove.FrameTransform), which their 3D, Image and
// Plot panels understand without configuration; the telemetry is our own skytopia.Telemetry.
// Frames: "world" (z up), "body" (FLU, moved by /tf at every step) and "camera" (OpenCV optical,
// fixed on the body by one /tf message at the start, from render::CameraMount's default).
// Quaternions are written x, y, z, w as Foxglove wants. A NaN is written as JSON null.
// Nothing here knows where a state comes from: the store's rows and the station's live telemetry
// are each turned into a BodyState by their own side.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "engine/eval/episode.h"

namespace skytopia::server::foxglove {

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

/// The vehicle at one control step, as the pose, tf and telemetry channels carry it.
struct BodyState {
  int step = 0;
  double time = 0.0;  ///< simulated seconds since the start
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  Eigen::Vector3f velocity = Eigen::Vector3f::Zero();  ///< world
  Eigen::Vector3f command = Eigen::Vector3f::Zero();   ///< vx, vy, yaw_rate
  float clearance = 0.f;
  float goal_distance = 0.f;
};

/// The channels of one flight, in the order of ChannelKind.
std::span<const ChannelDef> flight_channels();
/// The JSON Schema text of a schema that flight_channels names; throws core::InternalError for
/// any other name.
std::string schema_json(std::string_view schema);

/// foxglove.CompressedImage: the JPEG the camera saw, base64 in "data", in frame "camera".
std::string camera_json(uint64_t log_time, std::span<const uint8_t> jpeg);
/// foxglove.PoseInFrame: the body's pose in "world".
std::string pose_json(uint64_t log_time, const BodyState& body);
/// foxglove.FrameTransform world → body.
std::string body_tf_json(uint64_t log_time, const BodyState& body);
/// foxglove.FrameTransform body → camera, fixed.
std::string camera_tf_json(uint64_t log_time);
/// skytopia.Telemetry: step, command, velocity, clearance and goal distance.
std::string telemetry_json(uint64_t log_time, const BodyState& body);
/// foxglove.PoseInFrame: the goal position, heading its goal yaw.
std::string goal_json(uint64_t log_time, const eval::Episode& episode);
/// foxglove.PosesInFrame: the expert planner's reference path, each pose heading along it.
std::string planned_path_json(uint64_t log_time, const eval::Episode& episode);

}  // namespace skytopia::server::foxglove
