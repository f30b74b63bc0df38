#include "server/foxglove/flight_channels.h"

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/render/camera.h"
#include "server/foxglove/base64.h"

namespace skytopia::server::foxglove {
namespace {

using nlohmann::json;

constexpr ChannelDef kChannels[] = {
    {ChannelKind::kCamera, "/camera", "foxglove.CompressedImage", "the FPV camera, JPEG"},
    {ChannelKind::kPose, "/pose", "foxglove.PoseInFrame", "the body's pose in world, 50 Hz"},
    {ChannelKind::kTf, "/tf", "foxglove.FrameTransform",
     "world to body at every step, body to camera once"},
    {ChannelKind::kTelemetry, "/telemetry", "skytopia.Telemetry",
     "command, velocity, clearance and goal distance, 50 Hz"},
    {ChannelKind::kGoal, "/goal", "foxglove.PoseInFrame", "the goal, once at the start"},
    {ChannelKind::kPlannedPath, "/planned_path", "foxglove.PosesInFrame",
     "the expert planner's reference path, once at the start"},
};
static_assert(std::size(kChannels) == kChannelKinds);

// ---- schemas

json number() { return {{"type", "number"}}; }
json text() { return {{"type", "string"}}; }

json object(const std::string& title, const json& properties) {
  json o = {{"title", title}, {"type", "object"}, {"properties", properties}};
  json required = json::array();
  for (const auto& [key, value] : properties.items()) required.push_back(key);
  o["required"] = required;
  return o;
}

json time_schema() {
  return object("time", {{"sec", {{"type", "integer"}, {"minimum", 0}}},
                         {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}});
}
json vector3_schema() {
  return object("foxglove.Vector3", {{"x", number()}, {"y", number()}, {"z", number()}});
}
json quaternion_schema() {
  return object("foxglove.Quaternion",
                {{"x", number()}, {"y", number()}, {"z", number()}, {"w", number()}});
}
json pose_schema() {
  return object("foxglove.Pose",
                {{"position", vector3_schema()}, {"orientation", quaternion_schema()}});
}

json schema_of(std::string_view name) {
  if (name == "foxglove.CompressedImage")
    return object("foxglove.CompressedImage",
                  {{"timestamp", time_schema()},
                   {"frame_id", text()},
                   {"data", {{"type", "string"}, {"contentEncoding", "base64"}}},
                   {"format", text()}});
  if (name == "foxglove.PoseInFrame")
    return object("foxglove.PoseInFrame",
                  {{"timestamp", time_schema()}, {"frame_id", text()}, {"pose", pose_schema()}});
  if (name == "foxglove.PosesInFrame")
    return object("foxglove.PosesInFrame",
                  {{"timestamp", time_schema()},
                   {"frame_id", text()},
                   {"poses", {{"type", "array"}, {"items", pose_schema()}}}});
  if (name == "foxglove.FrameTransform")
    return object("foxglove.FrameTransform", {{"timestamp", time_schema()},
                                              {"parent_frame_id", text()},
                                              {"child_frame_id", text()},
                                              {"translation", vector3_schema()},
                                              {"rotation", quaternion_schema()}});
  if (name == "skytopia.Telemetry")
    return object(
        "skytopia.Telemetry",
        {{"timestamp", time_schema()},
         {"step", {{"type", "integer"}}},
         {"time", number()},
         {"command",
          object("command", {{"vx", number()}, {"vy", number()}, {"yaw_rate", number()}})},
         {"velocity", vector3_schema()},
         {"speed", number()},
         {"clearance", number()},
         {"goal_distance", number()}});
  throw core::InternalError("no flight schema named " + std::string(name));
}

// ---- messages

json time_json(uint64_t ns) { return {{"sec", ns / 1'000'000'000}, {"nsec", ns % 1'000'000'000}}; }
json vector3_json(float x, float y, float z) { return {{"x", x}, {"y", y}, {"z", z}}; }
json vector3_json(const Eigen::Vector3f& v) { return vector3_json(v.x(), v.y(), v.z()); }
json quaternion_json(const Eigen::Quaternionf& q) {
  return {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}};
}
json pose_json(const Eigen::Vector3f& p, const Eigen::Quaternionf& q) {
  return {{"position", vector3_json(p)}, {"orientation", quaternion_json(q)}};
}

Eigen::Quaternionf heading(float yaw) {
  return Eigen::Quaternionf(Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()));
}

json transform_json(uint64_t t, std::string_view parent, std::string_view child,
                    const Eigen::Vector3f& translation, const Eigen::Quaternionf& rotation) {
  return {{"timestamp", time_json(t)},
          {"parent_frame_id", parent},
          {"child_frame_id", child},
          {"translation", vector3_json(translation)},
          {"rotation", quaternion_json(rotation)}};
}

}  // namespace

std::span<const ChannelDef> flight_channels() { return kChannels; }

std::string schema_json(std::string_view schema) { return schema_of(schema).dump(); }

std::string camera_json(uint64_t log_time, std::span<const uint8_t> jpeg) {
  // Built by hand: dumping a json value would copy the base64 text of every frame once more.
  std::string out = R"({"timestamp":)" + time_json(log_time).dump() + R"(,"frame_id":")" +
                    std::string(kCameraFrame) + R"(","format":"jpeg","data":")";
  out.reserve(out.size() + (jpeg.size() + 2) / 3 * 4 + 2);
  append_base64(jpeg, &out);
  out += "\"}";
  return out;
}

std::string pose_json(uint64_t log_time, const BodyState& body) {
  return json({{"timestamp", time_json(log_time)},
               {"frame_id", kWorldFrame},
               {"pose", pose_json(body.position, body.orientation)}})
      .dump();
}

std::string body_tf_json(uint64_t log_time, const BodyState& body) {
  return transform_json(log_time, kWorldFrame, kBodyFrame, body.position, body.orientation).dump();
}

std::string camera_tf_json(uint64_t log_time) {
  // The camera of a body at the origin: its pose in the world is then its pose on the body.
  const render::Camera camera = render::Camera::from_body(
      render::Intrinsics::from_fov(render::kDefaultFovDeg, render::kDefaultSize,
                                   render::kDefaultSize),
      Eigen::Vector3f::Zero(), Eigen::Quaternionf::Identity(), render::CameraMount{});
  const Eigen::Isometry3f& body_from_camera = camera.world_from_camera();
  return transform_json(log_time, kBodyFrame, kCameraFrame, body_from_camera.translation(),
                        Eigen::Quaternionf(body_from_camera.rotation()))
      .dump();
}

std::string telemetry_json(uint64_t log_time, const BodyState& body) {
  const Eigen::Vector3f& c = body.command;
  return json({{"timestamp", time_json(log_time)},
               {"step", body.step},
               {"time", body.time},
               {"command", {{"vx", c.x()}, {"vy", c.y()}, {"yaw_rate", c.z()}}},
               {"velocity", vector3_json(body.velocity)},
               {"speed", body.velocity.norm()},
               {"clearance", body.clearance},
               {"goal_distance", body.goal_distance}})
      .dump();
}

std::string goal_json(uint64_t log_time, const eval::Episode& episode) {
  return json({{"timestamp", time_json(log_time)},
               {"frame_id", kWorldFrame},
               {"pose", pose_json(episode.goal_position, heading(episode.goal_yaw))}})
      .dump();
}

std::string planned_path_json(uint64_t log_time, const eval::Episode& episode) {
  const std::vector<Eigen::Vector3f>& path = episode.reference_path;
  json poses = json::array();
  float yaw = episode.start_yaw;
  for (size_t i = 0; i < path.size(); ++i) {
    // Each pose heads to the next point; the last keeps the heading of the segment before it.
    if (i + 1 < path.size() && (path[i + 1] - path[i]).head<2>().norm() > 1e-6f)
      yaw = std::atan2(path[i + 1].y() - path[i].y(), path[i + 1].x() - path[i].x());
    poses.push_back(pose_json(path[i], heading(yaw)));
  }
  return json({{"timestamp", time_json(log_time)}, {"frame_id", kWorldFrame}, {"poses", poses}})
      .dump();
}

}  // namespace skytopia::server::foxglove
