// Small synthetic demonstration folders for the policy tests: real JPEG frames whose content
// moves with the commands, so every objective has something to learn from.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>

#include "engine/eval/demonstrations.h"
#include "engine/render/image_io.h"

namespace skytopia::policy::testing {

/// A 32² view: a grey gradient and a bright bar whose column follows `phase`, and whose
/// brightness follows `forward` (how far the drone has flown).
inline render::Frame synthetic_view(float phase, float forward) {
  render::Frame f = render::Frame::sized(32, 32, false, false);
  const int bar = 16 + static_cast<int>(std::lround(10 * std::sin(phase)));
  for (int v = 0; v < 32; ++v)
    for (int u = 0; u < 32; ++u) {
      const bool on = std::abs(u - bar) <= 2;
      const uint8_t level = static_cast<uint8_t>(40 + 4 * v);
      uint8_t* p = &f.rgb[(v * 32 + u) * 3];
      p[0] = on ? static_cast<uint8_t>(150 + 100 * std::sin(forward) * std::sin(forward)) : level;
      p[1] = on ? 220 : level;
      p[2] = on ? 60 : static_cast<uint8_t>(255 - level);
    }
  return f;
}

/// `flights` flights of `steps` steps in DIR (replaced), in the layout `skytopia collect` writes.
inline void write_demonstrations(const std::string& dir, int flights, int steps) {
  std::filesystem::remove_all(dir);
  eval::DemoWriter w(dir);
  for (int i = 0; i < flights; ++i) {
    eval::Flight f;
    f.episode.episode_id = "indoor-01/" + std::to_string(i);
    f.episode.scene_id = "indoor-01";
    f.episode.geodesic_distance = 3.f;
    f.index = i;
    f.outcome.termination = eval::Termination::kSuccess;
    f.outcome.steps = steps;
    float phase = 0.3f * i, forward = 0.f, x = 0.f, y = 0.f;
    for (int t = 0; t < steps; ++t) {
      const float vx = 0.6f + 0.5f * std::sin(0.11f * t + i);
      const float vy = 0.3f * std::cos(0.07f * t + 2 * i);
      const float yaw_rate = 0.9f * std::sin(0.13f * t + 0.5f * i);
      std::array<float, eval::kDemoColumns> row{};
      row[0] = static_cast<float>(t);
      row[1] = vx;  // body velocity, as the state shows it
      row[2] = vy;
      row[6] = yaw_rate;         // wz
      row[7] = 5.f - 0.02f * t;  // goal vector
      row[8] = 1.f + 0.1f * i;
      row[10] = std::cos(phase / 2);  // qw, qz: the heading
      row[13] = std::sin(phase / 2);
      row[14] = vx;
      row[15] = vy;
      row[16] = yaw_rate;
      row[17] = x;  // the true pose, on the frames' clock of 0.2 s a step
      row[18] = y;
      row[20] = phase;
      f.steps.push_back(row);
      f.frames.push_back(render::encode_jpeg(synthetic_view(phase, forward), 95));
      x += (std::cos(phase) * vx - std::sin(phase) * vy) * 0.2f;
      y += (std::sin(phase) * vx + std::cos(phase) * vy) * 0.2f;
      phase += yaw_rate * 0.2f;
      forward += vx * 0.2f;
    }
    f.goal_view = render::encode_jpeg(synthetic_view(phase, forward), 95);
    w.write_flight(f);
  }
  w.write_manifest();
}

}  // namespace skytopia::policy::testing
