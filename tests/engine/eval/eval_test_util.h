// Inline scenes and scripted agents shared by the eval tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/eval/agent.h"
#include "engine/scene/scene_folder.h"

namespace skytopia::eval::testing {

/// A 10 x 10 x 4 m room "room" with `bounds`, whose SDF grid (0.1 m cells from the origin) holds
/// `distance` of each cell's (x, y): only the SDF and the spec, no Gaussians.
template <class Distance>
scene::Scene room(const scene::Aabb& bounds, Distance distance) {
  scene::Scene s;
  s.spec.id = "room";
  s.spec.bounds = bounds;
  s.spec.flight_z_min = 0.8f;
  s.spec.flight_z_max = 2.f;
  const float h = 0.1f;
  const Eigen::Vector3i dims(101, 101, 41);
  std::vector<float> v(static_cast<size_t>(dims.prod()));
  for (int k = 0; k < dims.z(); ++k)
    for (int j = 0; j < dims.y(); ++j)
      for (int i = 0; i < dims.x(); ++i)
        v[static_cast<size_t>(i + dims.x() * (j + dims.y() * k))] = distance(h * i, h * j);
  s.sdf = scene::Sdf(Eigen::Vector3f::Zero(), h, dims, std::move(v));
  return s;
}

/// The room, bounds 0.5 m inside the SDF grid, with a wall filling x in [6, 6.5].
inline scene::Scene walled_room() {
  return room({{0.5f, 0.5f, 0.f}, {9.5f, 9.5f, 4.f}},
              [](float x, float) { return std::max(6.f - x, x - 6.5f); });
}

/// An episode in walled_room from `start` to `goal` with a straight reference path.
inline Episode room_episode(const Eigen::Vector3f& start, const Eigen::Vector3f& goal) {
  Episode e;
  e.episode_id = "room/0000";
  e.scene_id = "room";
  e.start_position = start;
  e.goal_position = goal;
  e.reference_path = {start, goal};
  e.geodesic_distance = (goal - start).norm();
  e.euclidean_distance = e.geodesic_distance;
  return e;
}

/// Flies one fixed command in chunks of `chunk`, and remembers what it saw.
class ScriptedAgent : public Agent {
 public:
  ScriptedAgent(physics::Command command, int chunk) : command_(command), chunk_(chunk) {}
  std::string name() const override { return "scripted"; }
  bool uses_images() const override { return false; }
  void reset(const Episode&, GoalMode, uint64_t) override { seen.clear(); }
  std::vector<physics::Command> act(const Observation& o) override {
    seen.push_back(o);
    return std::vector<physics::Command>(static_cast<size_t>(chunk_), command_);
  }
  std::vector<Observation> seen;

 private:
  physics::Command command_;
  int chunk_;
};

}  // namespace skytopia::eval::testing
