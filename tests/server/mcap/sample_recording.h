// Recorded flights made directly in an episode store, for the MCAP export's tests, the CLI test and
// the export bench: steps at 50 Hz along a curve, a frame every `frame_every` steps, and an episode
// with a reference path, as the station's recorder would leave them.
//
//   server::station::EpisodeStore store(path);
//   const int64_t id = testing::record_sample_run(&store, {.agent = "expert", .steps = 120});
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/eval/episode.h"
#include "engine/physics/quadrotor.h"
#include "server/station/episode_store.h"

namespace skytopia::testing {

struct SampleRun {
  std::string agent = "expert";
  std::string comparison{};  ///< empty: a flight on its own
  int steps = 120;
  int frame_every = 2;          ///< a frame before every this many steps, from step 0
  size_t frame_bytes = 300;     ///< about this many bytes per frame
  std::vector<uint8_t> jpeg{};  ///< when set, every frame is these bytes instead
  bool finish = true;           ///< false leaves the episode in flight
};

inline eval::Episode sample_recorded_episode() {
  eval::Episode e;
  e.episode_id = "indoor-01/0007";
  e.scene_id = "indoor-01";
  e.start_position = {1.f, 2.f, 1.5f};
  e.start_yaw = 0.25f;
  e.goal_position = {6.f, 4.f, 1.5f};
  e.goal_yaw = 1.1f;
  e.reference_path = {{1.f, 2.f, 1.5f}, {3.f, 2.5f, 1.5f}, {5.f, 3.5f, 1.5f}, {6.f, 4.f, 1.5f}};
  e.geodesic_distance = 5.6f;
  e.euclidean_distance = 5.4f;
  e.seed = 7;
  return e;
}

inline server::station::StepRow sample_step(int i) {
  server::station::StepRow s;
  s.step = i;
  s.time = i * physics::kControlDt;  // in float, as the station stamps its steps
  const float t = static_cast<float>(i) * 0.01f;
  s.position[0] = 1.f + 5.f * t;
  s.position[1] = 2.f + 2.f * std::sin(t);
  s.position[2] = 1.5f;
  s.orientation[0] = std::cos(t / 2);
  s.orientation[3] = std::sin(t / 2);
  s.velocity[0] = 0.5f;
  s.velocity[1] = std::cos(t) * 0.2f;
  s.command[0] = 0.5f;
  s.command[2] = 0.1f;
  s.clearance = 0.8f + t;
  s.goal_distance = 5.4f - t;
  return s;
}

/// JPEG-like bytes whose content and length depend on the step.
inline std::vector<uint8_t> sample_frame(int step, size_t bytes) {
  std::vector<uint8_t> f = {0xFF, 0xD8};
  for (size_t i = 0; i < bytes + static_cast<size_t>(step % 7); ++i)
    f.push_back(static_cast<uint8_t>(i * 31 + static_cast<size_t>(step)));
  f.push_back(0xFF);
  f.push_back(0xD9);
  return f;
}

/// Records one run into `store` and returns its id.
inline int64_t record_sample_run(server::station::EpisodeStore* store, const SampleRun& run) {
  const eval::Episode episode = sample_recorded_episode();
  server::station::EpisodeInfo info;
  info.episode_json = eval::format_episode(episode);
  info.episode_id = episode.episode_id;
  info.scene_id = episode.scene_id;
  info.agent = run.agent;
  info.mode = "point";
  info.seed = 42;
  info.comparison = run.comparison;
  const int64_t id = store->begin(info);
  std::vector<server::station::StepRow> batch;
  for (int i = 0; i < run.steps; ++i) {
    if (run.frame_every > 0 && i % run.frame_every == 0)
      store->add_frame(id, i, run.jpeg.empty() ? sample_frame(i, run.frame_bytes) : run.jpeg);
    batch.push_back(sample_step(i));
    if (batch.size() == 50 || i + 1 == run.steps) {
      store->add_steps(id, batch);
      batch.clear();
    }
  }
  if (run.finish) store->finish(id, "success", R"({"termination":"success"})");
  return id;
}

}  // namespace skytopia::testing
