// What the ground station's flights and WebSocket side (ground_station.cpp) and its REST routes
// (ground_station_http.cpp) share: a scene's views, a flight, and pieces of the protocol's JSON.
//
//   c->send_text(station::error_message("no running flight", "stop").dump());
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "engine/eval/episode.h"
#include "engine/nav/scene_cache.h"
#include "engine/render/renderer.h"
#include "engine/scene/scene_folder.h"
#include "server/station/ground_station.h"

namespace skytopia::server::station {

// The browser's views of a scene, made on first request, apart from the flights' renderer.
struct GroundStation::SceneViews {
  std::mutex lock;  // guards the three below
  std::string map_json;
  std::shared_ptr<const std::vector<uint8_t>> map_jpeg;
  std::unique_ptr<render::Renderer> view_renderer;  // goal-view previews
};

struct GroundStation::Flight {
  std::string id;
  uint32_t number = 0;
  FlightRequest request;  ///< its agent is this flight's
  std::string comparison;
  eval::Episode episode;
  std::shared_ptr<nav::CachedScene> scene;
  std::atomic<bool> stop{false};
  std::atomic<double> speed{1.0};
  std::atomic<bool> done{false};
  std::string recording_failure;  // guarded by the station's mutex_; empty while recording works
  std::thread thread;             // a comparison's runs share one thread, which the first run holds
};

/// The protocol's error message; `op` names the request it answers, when there is one.
inline nlohmann::json error_message(const std::string& message, const std::string& op = "") {
  nlohmann::json j = {{"op", "error"}, {"message", message}};
  if (!op.empty()) j["request"] = op;
  return j;
}

/// A world-frame horizontal velocity in the heading frame (forward, left): the frame of commands.
inline Eigen::Vector2f in_heading_frame(float heading, float vx, float vy) {
  const float c = std::cos(heading), s = std::sin(heading);
  return {c * vx + s * vy, -s * vx + c * vy};
}

}  // namespace skytopia::server::station
