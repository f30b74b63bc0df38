// Small synthetic demonstration folders for the policy tests: frames whose content moves with the
// commands, so every objective has something to learn from.
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "engine/eval/demonstrations.h"
#include "engine/render/frame.h"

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

/// `flights` flights of `steps` steps of 32² views in DIR (replaced), in the shards `skytopia
/// collect` writes. Each flight has three subgoals: subgoal g is shown up to row (g+1)·steps/3 and
/// its view is the frame there (the last: the final row's). With `hold_steps`, the flights arrive
/// that many rows before their end and hold still there, with zero commands. Flight i is in scene
/// indoor-0(1 + i % scenes).
inline void write_demonstrations(const std::string& dir, int flights, int steps, int hold_steps = 0,
                                 int scenes = 1) {
  std::filesystem::remove_all(dir);
  eval::DemoWriter w(dir, 32, /*flights_per_shard=*/4);
  for (int i = 0; i < flights; ++i) {
    eval::Flight f;
    f.episode.scene_id = "indoor-0" + std::to_string(1 + i % scenes);
    f.episode.episode_id = f.episode.scene_id + "/" + std::to_string(i);
    f.episode.geodesic_distance = 3.f;
    f.index = i;
    f.image_size = 32;
    f.outcome.termination = eval::Termination::kSuccess;
    f.outcome.steps = steps;
    float phase = 0.3f * i, forward = 0.f, x = 0.f, y = 0.f;
    const auto subgoal_of = [&](int t) { return std::min(2, t * 3 / steps); };
    if (hold_steps > 0) f.recording.arrival_step = steps - hold_steps;
    for (int t = 0; t < steps; ++t) {
      const bool holding = hold_steps > 0 && t >= steps - hold_steps;
      const float vx = holding ? 0.f : 0.6f + 0.5f * std::sin(0.11f * t + i);
      const float vy = holding ? 0.f : 0.3f * std::cos(0.07f * t + 2 * i);
      const float yaw_rate = holding ? 0.f : 0.9f * std::sin(0.13f * t + 0.5f * i);
      std::array<float, eval::kDemoColumns> row{};
      row[0] = static_cast<float>(t);
      row[1] = vx;  // body velocity, as the state shows it
      row[2] = vy;
      row[6] = yaw_rate;         // wz
      row[7] = 5.f - 0.02f * t;  // goal vector
      row[8] = 1.f + 0.1f * i;
      row[10] = std::cos(phase / 2);  // qw, qz: the heading
      row[13] = std::sin(phase / 2);
      row[14] = vx;  // the label
      row[15] = vy;
      row[16] = yaw_rate;
      row[17] = x;  // the true pose, on the frames' clock of 0.2 s a step
      row[18] = y;
      row[20] = phase;
      row[eval::demo_column("e_vx")] = vx;
      row[eval::demo_column("e_vy")] = vy;
      row[eval::demo_column("e_yaw_rate")] = yaw_rate;
      row[eval::demo_column("subgoal")] = static_cast<float>(subgoal_of(t));
      row[eval::demo_column("holding")] = holding ? 1.f : 0.f;
      row[eval::demo_column("expert_flying")] = 1.f;
      f.steps.push_back(row);
      const render::Frame v = synthetic_view(phase, forward);
      f.frames.insert(f.frames.end(), v.rgb.begin(), v.rgb.end());
      // Depth the view shows: farther up the image, and the bright bar 2 m away.
      for (int p = 0; p < 32 * 32; ++p)
        f.depth.push_back(v.rgb[p * 3 + 1] == 220 ? 20 : static_cast<uint8_t>(200 - 5 * (p / 32)));
      const bool last_of_subgoal = t + 1 == steps || subgoal_of(t + 1) != subgoal_of(t);
      if (last_of_subgoal) {
        f.episode.subgoals.push_back(
            {Eigen::Vector3f(x, y, 1.4f), phase, 1.f * f.episode.subgoals.size()});
        f.goal_views.insert(f.goal_views.end(), v.rgb.begin(), v.rgb.end());
      }
      x += (std::cos(phase) * vx - std::sin(phase) * vy) * 0.2f;
      y += (std::sin(phase) * vx + std::cos(phase) * vy) * 0.2f;
      phase += yaw_rate * 0.2f;
      forward += vx * 0.2f;
    }
    w.write_flight(f);
  }
  w.close();
}

}  // namespace skytopia::policy::testing
